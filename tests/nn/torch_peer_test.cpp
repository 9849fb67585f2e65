// The training step against the PyTorch peer (shared/bench/torch_reference.py), both in
// double with dropout off so the functions are deterministic: as_coded() must give
// train_step_faithful's loss and gradient, and (Separate, AsCoded, no aux-weight gradient,
// no custom pass) train_step_lean's. Needs /usr/bin/python3 with torch (skipped otherwise).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "nn/model.hpp"
#include "nn/net.hpp"

namespace efference::nn {
namespace {

void write(const std::string& path, const std::vector<double>& v) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(double)));
}

void compare_with_peer(ModelOptions o, const char* mode) {
  if (std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 has no torch";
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
  const std::string cmd = "/usr/bin/python3 " EFFERENCE_SOURCE_DIR "/tests/nn/torch_step.py " +
                          std::string(EFFERENCE_SHARED_DIR) + " " + dir.string() + " " + mode +
                          " " + std::to_string(B);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::vector<double> peer(1 + L.total);
  {
    std::ifstream f(dir / "grads.bin", std::ios::binary);
    f.read(reinterpret_cast<char*>(peer.data()), std::streamsize(peer.size() * sizeof(double)));
    ASSERT_TRUE(f.good());
  }
  std::filesystem::remove_all(dir);

  Engine<double> e(o, L);
  std::vector<double> g(L.total);
  BatchT<double> bt{B, batch.data(), batch.data() + B * 1024, batch.data() + B * 1040,
                    batch.data() + B * 1056};
  const LossTerms lt = e.train_step(p.data(), bt, 1, g.data());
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

}  // namespace
}  // namespace efference::nn
