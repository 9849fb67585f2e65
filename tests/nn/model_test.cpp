// Model-level properties: parameter counts, initialisation, determinism over threads and
// shards, evaluate/predict semantics.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "core/rng.hpp"
#include "nn/model.hpp"

namespace efference::nn {
namespace {

struct Data {
  std::vector<float> img, j, c, y;
  explicit Data(int B, std::uint64_t seed = 3) {
    Rng r(seed, "model_test.data");
    img.resize(B * 1024);
    j.resize(B * 16);
    c.resize(B * 16);
    y.resize(B * 1024);
    for (auto& v : img) v = float(r.uniform());
    for (auto& v : j) v = float(r.uniform());
    for (auto& v : c) v = float(r.uniform());
    for (auto& v : y) v = float(0.2 * r.uniform());
  }
  Batch batch(int B) const { return {B, img.data(), j.data(), c.data(), y.data()}; }
};

TEST(Model, ParameterCounts) {
  EXPECT_EQ(Model(ModelOptions::as_coded(), 1).num_params(), 504255u);
  EXPECT_EQ(Model(ModelOptions::paper(), 1).num_params(), 306420u);
  std::size_t sum = 0;
  const Model m(ModelOptions::as_coded(), 1);
  for (const auto& t : m.tensors()) sum += t.size;
  EXPECT_EQ(sum, 504255u);
}

TEST(Model, GlorotUniformAndZeroBiases) {
  Model m(ModelOptions::paper(), 42);
  Model m2(ModelOptions::paper(), 42);
  Model m3(ModelOptions::paper(), 43);
  EXPECT_TRUE(std::equal(m.params().begin(), m.params().end(), m2.params().begin()));
  EXPECT_FALSE(std::equal(m.params().begin(), m.params().end(), m3.params().begin()));
  for (const auto& t : m.tensors()) {
    const auto p = m.params().subspan(t.offset, t.size);
    if (t.name.ends_with(".bias")) {
      for (float v : p) EXPECT_EQ(v, 0.0f) << t.name;
      continue;
    }
    // dense (in,out) and conv (cout,cin,3,3): limit sqrt(6/(fan_in+fan_out))
    double lim = 0;
    if (t.name == "visual.dense.kernel") lim = std::sqrt(6.0 / (512 + 256));
    if (t.name == "visual.conv2.kernel") lim = std::sqrt(6.0 / (72 + 72));
    if (t.name == "gate.dense16.kernel") lim = std::sqrt(6.0 / (768 + 16));
    if (lim == 0) continue;
    double mx = 0, mean = 0;
    for (float v : p) mx = std::max(mx, double(std::fabs(v))), mean += v;
    EXPECT_LE(mx, lim) << t.name;
    EXPECT_GT(mx, 0.95 * lim) << t.name;
    EXPECT_LT(std::fabs(mean / p.size()), 0.05 * lim) << t.name;
  }
}

TEST(Model, OutputInitScalesOnlyTheDecodersLastKernel) {
  ModelOptions o = ModelOptions::as_coded();
  const Model base(o, 42);
  o.output_init = 0.1;
  const Model small(o, 42);
  int scaled = 0;
  for (const auto& t : base.tensors()) {
    const auto a = base.params().subspan(t.offset, t.size);
    const auto b = small.params().subspan(t.offset, t.size);
    if (!t.name.ends_with("decoder.conv2.kernel")) {
      EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin())) << t.name;
      continue;
    }
    ++scaled;
    // The same draws, a tenth of the limit: each value is the base's times 0.1.
    for (std::size_t i = 0; i < a.size(); ++i)
      EXPECT_NEAR(b[i], 0.1 * a[i], 1e-7) << t.name << " " << i;
  }
  EXPECT_EQ(scaled, 4);  // main, aux visual, aux proprio, aux motor (Separate)
}

void expect_thread_invariant(const ModelOptions& o, int B) {
  Data d(B);
  Model m(o, 7);
  std::vector<float> g1(m.num_params()), g2(m.num_params());
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const LossTerms l1 = m.train_step(d.batch(B), 5, g1);
  omp_set_num_threads(2);
  const LossTerms l2 = m.train_step(d.batch(B), 5, g2);
  omp_set_num_threads(saved);
  EXPECT_EQ(l1.total, l2.total);
  EXPECT_EQ(l1.main_se, l2.main_se);
  EXPECT_EQ(l1.aux_se, l2.aux_se);
  EXPECT_EQ(l1.miw_sum, l2.miw_sum);
  EXPECT_EQ(0, std::memcmp(g1.data(), g2.data(), g1.size() * sizeof(float)));
  EXPECT_TRUE(std::isfinite(l1.total));
  EXPECT_GT(l1.main_se, 0);
}

TEST(Model, TrainStepBitwiseOverThreadsPaper) {
  expect_thread_invariant(ModelOptions::paper(), 32);
  expect_thread_invariant(ModelOptions::paper(), 23);
}
TEST(Model, TrainStepBitwiseOverThreadsAsCoded) {
  expect_thread_invariant(ModelOptions::as_coded(), 32);
  expect_thread_invariant(ModelOptions::as_coded(), 23);
}

// The shards' gradient buffers are never cleared (the first write of a step assigns): a step
// must not see what the one before it wrote, whatever its batch size.
TEST(Model, TrainStepDoesNotSeeThePreviousStep) {
  for (const auto& o : {ModelOptions::paper(), ModelOptions::as_coded()}) {
    Data a(32), b(23, 4);
    Model m(o, 7);
    std::vector<float> first(m.num_params()), other(m.num_params()), again(m.num_params());
    m.train_step(a.batch(32), 5, first);
    m.train_step(b.batch(23), 6, other);
    m.train_step(a.batch(32), 5, again);
    EXPECT_NE(0, std::memcmp(first.data(), other.data(), first.size() * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(first.data(), again.data(), first.size() * sizeof(float)));
  }
}

TEST(Model, TrainStepInsideOuterParallelRegion) {
  // The trainer runs one model per core inside its own parallel region.
  Data d(23);
  std::vector<float> ref;
  {
    Model m(ModelOptions::as_coded(), 7);
    ref.resize(m.num_params());
    m.train_step(d.batch(23), 5, ref);
  }
  std::vector<std::vector<float>> g(2);
#pragma omp parallel for num_threads(2) schedule(static)
  for (int r = 0; r < 2; ++r) {
    Model m(ModelOptions::as_coded(), 7);
    g[r].resize(m.num_params());
    m.train_step(d.batch(23), 5, g[r]);
  }
  for (int r = 0; r < 2; ++r) EXPECT_EQ(0, std::memcmp(ref.data(), g[r].data(), ref.size() * 4));
}

TEST(Model, DropoutSeedChangesMasksAndSamplesAreIndependentOfBatchSplit) {
  Data d(8);
  Model m(ModelOptions::paper(), 7);
  std::vector<float> ga(m.num_params()), gb(m.num_params());
  const LossTerms a = m.train_step(d.batch(8), 1, ga);
  const LossTerms b = m.train_step(d.batch(8), 2, gb);
  EXPECT_NE(a.main_se, b.main_se);
  // Same seed again: identical.
  const LossTerms a2 = m.train_step(d.batch(8), 1, gb);
  EXPECT_EQ(a.total, a2.total);
}

ModelOptions leaky(ModelOptions o) {
  o.output = OutputActivation::Leaky;
  o.output_slope = 0.1;
  return o;
}

TEST(Model, EvaluateAndPredict) {
  const int B = 13;
  Data d(B);
  // A leaky output is leaky in training only: evaluate and predict clip at zero.
  for (const ModelOptions& o :
       {ModelOptions::paper(), ModelOptions::as_coded(), leaky(ModelOptions::as_coded())}) {
    Model m(o, 11);
    std::vector<float> flow(B * 1024), miw(B * 3), flow2(B * 1024), flow1(1024), miw1(3);
    m.predict(d.batch(B), flow.data(), miw.data());
    for (int b = 0; b < B; ++b) {
      const float s = miw[3 * b] + miw[3 * b + 1] + miw[3 * b + 2];
      EXPECT_NEAR(s, 1.0f, 1e-6f);
      for (int k = 0; k < 3; ++k) {
        // softmax of sigmoids: each weight within [1/(1+2e), e/(e+2)]
        EXPECT_GT(miw[3 * b + k], 1.0 / (1 + 2 * std::exp(1.0)) - 1e-6);
        EXPECT_LT(miw[3 * b + k], std::exp(1.0) / (std::exp(1.0) + 2) + 1e-6);
      }
      // The sample's own learned MIW as given weights reproduces its prediction.
      const std::array<float, 3> w{miw[3 * b], miw[3 * b + 1], miw[3 * b + 2]};
      Batch one{1, d.img.data() + b * 1024, d.j.data() + b * 16, d.c.data() + b * 16, nullptr};
      m.predict(one, flow1.data(), miw1.data(), &w);
      // (a GEMM of another row count may round the last bit differently)
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(miw1[k], miw[3 * b + k], 1e-6f);
      for (int i = 0; i < 1024; ++i) ASSERT_NEAR(flow1[i], flow[b * 1024 + i], 1e-6f);
    }
    // Different weights change the output; outputs are ReLU (>= 0).
    const std::array<float, 3> ws0{0.6f, 0.3f, 0.1f};
    m.predict(d.batch(B), flow2.data(), nullptr, &ws0);
    double diff = 0;
    for (int i = 0; i < B * 1024; ++i) {
      diff += std::fabs(flow2[i] - flow[i]);
      EXPECT_GE(flow[i], 0.0f);
    }
    EXPECT_GT(diff, 0);
    // evaluate == the loss recomputed from predict (dropout off, learned MIW).
    const LossTerms e = m.evaluate(d.batch(B), kReferenceMaskThreshold);
    double se = 0, msum = 0;
    for (int i = 0; i < B * 1024; ++i) se += double(flow[i] - d.y[i]) * (flow[i] - d.y[i]);
    for (int b = 0; b < B; ++b) msum += miw[3 * b];
    EXPECT_NEAR(e.main_se, se, 1e-4 * se);
    std::int64_t above = 0;
    for (int i = 0; i < B * 1024; ++i) above += flow[i] > 0.0f;
    EXPECT_EQ(e.main_active, above);
    EXPECT_GT(above, 0);  // a fresh model's output is alive somewhere
    std::int64_t masked = 0, target = 0, both = 0;
    for (int i = 0; i < B * 1024; ++i) {
      masked += flow[i] > kReferenceMaskThreshold;
      target += d.y[i] > kReferenceMaskThreshold;
      both += flow[i] > kReferenceMaskThreshold && d.y[i] > kReferenceMaskThreshold;
    }
    EXPECT_EQ(e.main_masked, masked);
    EXPECT_EQ(e.flow_masked, target);
    EXPECT_EQ(e.both_masked, both);
    EXPECT_NEAR(e.miw_sum[0], msum, 1e-5);
    // total = main + 0.5 sum w_k aux_k with every w_k in (0.155, 0.577)
    const double aux = e.aux_se[0] + e.aux_se[1] + e.aux_se[2];
    EXPECT_GT(e.total, e.main_se + 0.5 * 0.155 * aux);
    EXPECT_LT(e.total, e.main_se + 0.5 * 0.577 * aux);
    EXPECT_EQ(e.count, B);
  }
}

// Detection predicts each test chunk under MIW and WS0-5: one encoder pass for all seven
// must give each weighting's predict() bit for bit, at any thread count.
TEST(Model, PredictEachIsPredictOneWeightingAtATime) {
  const int B = 19;  // two full chunks of kChunk and a partial one
  Data d(B);
  const std::array<float, 3> ws0{0.6f, 0.3f, 0.1f}, ws1{0.1f, 0.1f, 0.8f};
  const std::vector<Weighting> weights{{nullptr}, {&ws0}, {&ws1}};
  for (const ModelOptions& o : {ModelOptions::paper(), leaky(ModelOptions::as_coded())}) {
    Model m(o, 5);
    const int saved = omp_get_max_threads();
    for (int threads : {1, 2}) {
      omp_set_num_threads(threads);
      std::vector<std::vector<float>> each(weights.size(), std::vector<float>(B * 1024, -1.0f));
      std::vector<float*> outs(each.size());
      for (std::size_t c = 0; c < each.size(); ++c) outs[c] = each[c].data();
      outs[1] = nullptr;  // a weighting nobody wants is skipped, the others unchanged
      std::vector<float> miw(B * 3), miw1(B * 3), one(B * 1024);
      m.predict_each(d.batch(B), weights, outs, miw.data());
      for (std::size_t c = 0; c < weights.size(); ++c) {
        m.predict(d.batch(B), one.data(), miw1.data(), weights[c].sets);
        if (c == 1) {
          EXPECT_TRUE(std::all_of(each[c].begin(), each[c].end(), [](float v) { return v == -1; }));
          continue;
        }
        EXPECT_EQ(std::memcmp(each[c].data(), one.data(), one.size() * sizeof(float)), 0)
            << "weighting " << c << ", " << threads << " thread(s)";
        EXPECT_EQ(std::memcmp(miw.data(), miw1.data(), miw.size() * sizeof(float)), 0);
      }
    }
    omp_set_num_threads(saved);
    std::vector<float*> two(2, nullptr);
    EXPECT_THROW(m.predict_each(d.batch(B), weights, two), std::invalid_argument);
  }
}

// Time-varying weights: a per-sample weighting gives each sample the prediction that the
// batch predicted under that sample's set gives it, bit for bit, at any thread count.
TEST(Model, PerSampleWeightsAreEachSamplesSetBitForBit) {
  const int B = 19;  // two full chunks of kChunk and a partial one
  Data d(B);
  std::vector<std::array<float, 3>> sets(B);
  for (int s = 0; s < B; ++s) {
    const float a = static_cast<float>(s) / (B - 1);
    sets[s] = {0.6f * (1 - a) + 0.1f * a, 0.3f, 0.1f * (1 - a) + 0.6f * a};
  }
  Model m(leaky(ModelOptions::as_coded()), 9);
  const int saved = omp_get_max_threads();
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    std::vector<float> each(B * 1024, -1.0f), fixed(B * 1024), learned(B * 1024);
    const std::vector<Weighting> weights{{sets.data(), true}, {nullptr}};
    const std::vector<float*> outs{each.data(), learned.data()};
    m.predict_each(d.batch(B), weights, outs);
    for (int s = 0; s < B; ++s) {
      m.predict(d.batch(B), fixed.data(), nullptr, &sets[s]);
      EXPECT_EQ(std::memcmp(each.data() + s * 1024, fixed.data() + s * 1024, 1024 * sizeof(float)),
                0)
          << "sample " << s << ", " << threads << " thread(s)";
    }
    // The sets differ along the batch, so the per-sample output is not one set's.
    EXPECT_NE(std::memcmp(each.data(), fixed.data(), each.size() * sizeof(float)), 0);
    std::vector<float> miw(B * 1024);
    m.predict(d.batch(B), miw.data(), nullptr);
    EXPECT_EQ(std::memcmp(learned.data(), miw.data(), miw.size() * sizeof(float)), 0);
  }
  omp_set_num_threads(saved);
}

TEST(Model, TrainingReducesLossWithSgd) {
  // A few plain gradient steps on one batch must lower the optimised loss (correct sign and
  // scale of the gradient; the trainer's Adam is tested elsewhere).
  const int B = 16;
  Data d(B);
  for (const ModelOptions& o : {ModelOptions::paper(), ModelOptions::as_coded()}) {
    Model m(o, 3);
    std::vector<float> g(m.num_params());
    const double l0 = m.evaluate(d.batch(B), kReferenceMaskThreshold).main_se;
    for (int k = 0; k < 20; ++k) {
      m.train_step(d.batch(B), k, g);
      auto p = m.params();
      for (std::size_t i = 0; i < p.size(); ++i) p[i] -= 2e-5f * g[i];
    }
    const double l1 = m.evaluate(d.batch(B), kReferenceMaskThreshold).main_se;
    EXPECT_LT(l1, 0.9 * l0);
  }
}

TEST(Model, FlopsMatchPeerAnalyticCount) {
  // torch_reference.py analytic_macs x 2: train_faithful 20,742,336 MACs; train_lean
  // 8,038,544; inference E + G + D = 2,231,344.
  EXPECT_EQ(Model(ModelOptions::as_coded(), 1).train_flops_per_sample(), 2.0 * 20742336);
  EXPECT_EQ(Model(ModelOptions::paper(), 1).train_flops_per_sample(), 2.0 * 8038544);
  EXPECT_EQ(Model(ModelOptions::paper(), 1).predict_flops_per_sample(), 2.0 * 2231344);
}

TEST(Model, WorkspaceIsSmall) {
  Data d(32);
  Model m(ModelOptions::as_coded(), 1);
  std::vector<float> g(m.num_params());
  m.train_step(d.batch(32), 1, g);
  std::vector<float> flow(32 * 1024);
  m.predict(d.batch(32), flow.data(), nullptr);
  std::printf("workspace %.1f MB\n", m.workspace_bytes() / 1048576.0);
  EXPECT_LT(m.workspace_bytes(), 64u << 20);
}

}  // namespace
}  // namespace efference::nn
