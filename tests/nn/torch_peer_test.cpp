// The training step against the project's PyTorch peer (bench/torch_peer.py), both in double
// with dropout off so the functions are deterministic: as_coded() must give the peer's
// faithful loss and gradient, and (Separate, AsCoded, no aux-weight gradient, no custom pass)
// its lean ones. Where ../shared/bench/torch_reference.py exists (team machines), the same
// comparison runs against it too. The peer's counted FLOPs must equal
// Model::train_flops_per_sample. Needs /usr/bin/python3 with torch (skipped otherwise).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "core/rng.hpp"
#include "nn/model.hpp"
#include "nn/passes.hpp"

namespace efference::nn {
namespace {

void write(const std::string& path, const std::vector<double>& v) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(double)));
}

const std::string kPeer = EFFERENCE_SOURCE_DIR "/bench/torch_peer.py";
const std::string kReference = EFFERENCE_SHARED_DIR "/bench/torch_reference.py";

bool have_torch() { return std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") == 0; }

// Runs torch_step.py with `impl` (peer | reference) on the batch in `dir`: 1 + L.total
// values, the summed loss and the gradient.
std::vector<double> torch_step(const std::string& impl, const std::string& script,
                               const std::filesystem::path& dir, const char* mode, int B,
                               std::size_t n) {
  std::filesystem::remove(dir / "grads.bin");
  const std::string cmd = "/usr/bin/python3 " EFFERENCE_SOURCE_DIR "/tests/nn/torch_step.py " +
                          impl + " '" + script + "' " + dir.string() + " " + mode + " " +
                          std::to_string(B);
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::vector<double> out(n);
  std::ifstream f(dir / "grads.bin", std::ios::binary);
  f.read(reinterpret_cast<char*>(out.data()), std::streamsize(out.size() * sizeof(double)));
  EXPECT_TRUE(f.good()) << cmd;
  return out;
}

void compare_with_peer(ModelOptions o, const char* mode) {
  if (!have_torch()) GTEST_SKIP() << "/usr/bin/python3 has no torch";
  o.dropout = 0.0;
  const int B = 6;
  ParamLayout L(o.aux_decoder);
  Model m(o, 17);
  std::vector<double> p(m.params().begin(), m.params().end());
  Rng r(17, "torch_peer_test");
  for (const auto& t : L.tensors)
    if (t.name.ends_with(".bias"))
      for (std::size_t i = 0; i < t.size; ++i) p[t.offset + i] = r.uniform(-0.05, 0.15);
  std::vector<double> batch(B * 2080);
  for (int i = 0; i < B * 2080; ++i) batch[i] = i < B * 1056 ? r.uniform() : 0.3 * r.uniform();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("efference_torch_peer_" + std::to_string(::getpid()) + "_" + mode);
  std::filesystem::create_directories(dir);
  write(dir / "params.bin", p);
  write(dir / "batch.bin", batch);
  std::vector<std::pair<std::string, std::string>> impls = {{"peer", kPeer}};
  if (std::filesystem::exists(kReference)) impls.emplace_back("reference", kReference);
  std::vector<std::vector<double>> results;
  for (const auto& [impl, script] : impls)
    results.push_back(torch_step(impl, script, dir, mode, B, 1 + L.total));
  std::filesystem::remove_all(dir);

  Passes<double> e(o, L);
  std::vector<double> g(L.total);
  BatchT<double> bt{B, batch.data(), batch.data() + B * 1024, batch.data() + B * 1040,
                    batch.data() + B * 1056};
  const LossTerms lt = e.train_step(p.data(), bt, 1, g.data());
  for (std::size_t k = 0; k < impls.size(); ++k) {
    SCOPED_TRACE(impls[k].first);
    const std::vector<double>& peer = results[k];
    EXPECT_NEAR(lt.total, peer[0], 1e-10 * std::fabs(peer[0])) << mode;
    for (const auto& t : L.tensors) {
      double num = 0, den = 0;
      for (std::size_t i = t.offset; i < t.offset + t.size; ++i) {
        num += (g[i] - peer[1 + i]) * (g[i] - peer[1 + i]);
        den += peer[1 + i] * peer[1 + i];
      }
      EXPECT_LE(std::sqrt(num), 1e-9 * std::sqrt(den) + 1e-12) << mode << " " << t.name;
    }
  }
}

TEST(TorchPeer, AsCodedEqualsFaithfulStep) {
  compare_with_peer(ModelOptions::as_coded(), "faithful");
}

TEST(TorchPeer, LeanStep) {
  ModelOptions o;
  o.aux_decoder = AuxDecoder::Separate;
  o.regulariser = Regulariser::AsCoded;
  o.aux_weight_gradient = false;
  o.custom_fusion_pass = false;
  compare_with_peer(o, "lean");
}

// The peer counts the products its step executes; `bench train --peer` divides by that
// count, so it must be efference's for the preset each mode stands for.
TEST(TorchPeer, CountedFlopsEqualTheModels) {
  if (!have_torch()) GTEST_SKIP() << "/usr/bin/python3 has no torch";
  const std::pair<const char*, ModelOptions> modes[] = {{"faithful", ModelOptions::as_coded()},
                                                        {"lean", ModelOptions::paper()}};
  for (const auto& [mode, opts] : modes) {
    SCOPED_TRACE(mode);
    const std::string cmd =
        "/usr/bin/python3 '" + kPeer + "' --mode " + mode + " --samples 32 --warmup 0 --threads 1";
    FILE* f = ::popen(cmd.c_str(), "r");
    ASSERT_NE(f, nullptr);
    std::string out;
    char buf[4096];
    while (std::fgets(buf, sizeof buf, f)) out += buf;
    ASSERT_EQ(::pclose(f), 0) << cmd;
    const nlohmann::json j = nlohmann::json::parse(out);
    const Model m(opts, 1);
    EXPECT_EQ(j.at("flops_per_sample").get<double>(), m.train_flops_per_sample());
    // Separate aux decoders in both modes: the as-coded parameter count.
    EXPECT_EQ(j.at("params").get<std::size_t>(), Model(ModelOptions::as_coded(), 1).num_params());
    EXPECT_EQ(j.at("mode").get<std::string>(), mode);
  }
}

// `efference bench train --peer` end to end: both steps timed in one invocation, the peer's
// JSON read back and reported beside efference's.
TEST(TorchPeer, BenchTrainRunsThePeer) {
  if (!have_torch()) GTEST_SKIP() << "/usr/bin/python3 has no torch";
  const std::string cmd = std::string(EFFERENCE_BINARY) +
                          " bench train --variant as-coded --samples 64 --warmup 0 --threads 1 "
                          "--peer --format json";
  FILE* f = ::popen(cmd.c_str(), "r");
  ASSERT_NE(f, nullptr);
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, f)) out += buf;
  ASSERT_EQ(::pclose(f), 0) << cmd;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("peer_mode"), "faithful");
  EXPECT_EQ(j.at("peer").at("mode"), "faithful");
  EXPECT_EQ(j.at("samples").get<int>(), 64);
  EXPECT_EQ(j.at("peer").at("samples").get<int>(), 64);
  EXPECT_EQ(j.at("peer_flops_per_sample").get<double>(), j.at("flops_per_sample").get<double>());
  const double ours = j.at("samples_per_s").get<double>(),
               peer = j.at("peer_samples_per_s").get<double>();
  EXPECT_GT(peer, 0);
  EXPECT_DOUBLE_EQ(j.at("ratio_vs_peer").get<double>(), ours / peer);
}

}  // namespace
}  // namespace efference::nn
