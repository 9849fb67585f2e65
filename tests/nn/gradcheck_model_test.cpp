// Whole-model gradient checks in double for every variant: the analytic gradient of
// train_step's `total` against central differences on entries of every parameter tensor.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "gradcheck.hpp"
#include "nn/model.hpp"
#include "nn/passes.hpp"

namespace efference::nn {
namespace {

constexpr std::uint64_t kSeed = 20240531;

struct Inputs {
  std::vector<double> img, j, c, y;
  BatchT<double> batch(int B) const { return {B, img.data(), j.data(), c.data(), y.data()}; }
};

Inputs make_inputs(int B, std::uint64_t seed) {
  Rng r(seed, "gradcheck.inputs");
  Inputs in;
  in.img.resize(B * 1024);
  in.j.resize(B * 16);
  in.c.resize(B * 16);
  in.y.resize(B * 1024);
  for (auto& v : in.img) v = r.uniform();
  for (auto& v : in.j) v = r.uniform();
  for (auto& v : in.c) v = r.uniform();
  for (auto& v : in.y) v = 0.3 * r.uniform();
  return in;
}

// Float Glorot init, converted; biases made nonzero so their paths are exercised.
std::vector<double> make_params(const ModelOptions& o, const ParamLayout& L, std::uint64_t seed) {
  Model m(o, seed);
  std::vector<double> p(m.params().begin(), m.params().end());
  Rng r(seed, "gradcheck.bias");
  for (const auto& t : L.tensors)
    if (t.name.ends_with(".bias"))
      for (std::size_t i = 0; i < t.size; ++i) p[t.offset + i] = r.uniform(-0.05, 0.15);
  return p;
}

void check_model(const ModelOptions& o, int B) {
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  ParamLayout L(o.aux_decoder);
  std::vector<double> p = make_params(o, L, kSeed);
  Inputs in = make_inputs(B, kSeed);
  Passes<double> e(o, L);
  std::vector<double> g(L.total), g2(L.total);
  const std::uint64_t drop_seed = 99;
  const LossTerms l0 = e.train_step(p.data(), in.batch(B), drop_seed, g.data());
  e.freeze_detached(true);
  // The hook reproduces the unfrozen step at the same point.
  const LossTerms l1 = e.train_step(p.data(), in.batch(B), drop_seed, g2.data());
  ASSERT_EQ(l0.total, l1.total);
  ASSERT_EQ(g, g2);
  auto f = [&] { return e.train_step(p.data(), in.batch(B), drop_seed, g2.data()).total; };
  Rng pick(kSeed, "gradcheck.pick");
  const double atol = 1e-16 * std::fabs(l0.total) / 1e-6 * 50;
  for (const auto& t : L.tensors) {
    // the largest analytic entry plus a random one
    std::vector<std::size_t> idx;
    std::size_t best = t.offset;
    for (std::size_t i = t.offset; i < t.offset + t.size; ++i)
      if (std::fabs(g[i]) > std::fabs(g[best])) best = i;
    idx.push_back(best);
    idx.push_back(t.offset + pick.below(t.size));
    test::check_entries(t.name, p, idx, g, f, 1e-5, atol);
  }
}

ModelOptions mixed(AuxDecoder a, Regulariser r, bool awg, bool custom) {
  ModelOptions o;
  o.aux_decoder = a;
  o.regulariser = r;
  o.aux_weight_gradient = awg;
  o.custom_fusion_pass = custom;
  return o;
}

// 5 samples over 4 shards: shard sizes 2,1,1,1 (the batch mean couples them).
TEST(GradcheckModel, Paper) { check_model(ModelOptions::paper(), 5); }
TEST(GradcheckModel, AsCoded) { check_model(ModelOptions::as_coded(), 5); }
TEST(GradcheckModel, SeparatePaperRegulariser) {
  check_model(mixed(AuxDecoder::Separate, Regulariser::Paper, true, false), 3);
}
TEST(GradcheckModel, SharedAsCodedNoAuxWeightGradient) {
  check_model(mixed(AuxDecoder::Shared, Regulariser::AsCoded, false, false), 3);
}
TEST(GradcheckModel, CustomPassWithAuxWeightGradientNoRegulariser) {
  check_model(mixed(AuxDecoder::Shared, Regulariser::None, true, true), 3);
}
// The remedy for the dying output: leaky in training (a large slope, so the check sees it).
TEST(GradcheckModel, AsCodedLeakyOutput) {
  ModelOptions o = ModelOptions::as_coded();
  o.output = OutputActivation::Leaky;
  o.output_slope = 0.2;
  check_model(o, 3);
}
TEST(GradcheckModel, PaperLeakyOutput) {
  ModelOptions o = ModelOptions::paper();
  o.output = OutputActivation::Leaky;
  o.output_slope = 0.2;
  check_model(o, 3);
}
TEST(GradcheckModel, CustomPassPaperRegulariserSeparate) {
  check_model(mixed(AuxDecoder::Separate, Regulariser::Paper, false, true), 2);
}

}  // namespace
}  // namespace efference::nn
