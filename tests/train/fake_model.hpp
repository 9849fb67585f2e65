#pragma once
// Stand-ins for the trainer's tests: a linear flow model over the scaled joints and
// commands (with input dropout drawn from the dropout seed), and a learnable synthetic
// dataset whose flow is a linear function of the commands.
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "core/rng.hpp"
#include "train/loop.hpp"
#include "train/samples.hpp"

namespace efference::train::testing {

class LinearFlowModel final : public LoopModel {
 public:
  static constexpr int kIn = 2 * kJoints + 1;  // joints, commands, bias
  explicit LinearFlowModel(std::uint64_t seed) : w_(static_cast<std::size_t>(kPixels) * kIn) {
    Rng rng(seed, "fake-init");
    for (auto& x : w_) x = static_cast<float>(rng.uniform(-0.05, 0.05));
  }
  std::span<float> params() override { return w_; }
  std::uint64_t layout_hash() const override { return 0x1234; }

  nn::LossTerms train_step(const nn::Batch& b, std::uint64_t seed,
                           std::span<float> grads) override {
    std::fill(grads.begin(), grads.end(), 0.0f);
    return pass(b, &seed, grads.data());
  }
  nn::LossTerms evaluate(const nn::Batch& b, float) override { return pass(b, nullptr, nullptr); }

 private:
  nn::LossTerms pass(const nn::Batch& b, const std::uint64_t* seed, float* grads) {
    nn::LossTerms t;
    float x[kIn];
    for (int s = 0; s < b.size; ++s) {
      for (int k = 0; k < kJoints; ++k) {
        x[k] = b.joints[s * kJoints + k];
        x[kJoints + k] = b.commands[s * kJoints + k];
      }
      x[kIn - 1] = 1.0f;
      if (seed) {  // dropout 0.2 on the joints (the flow does not depend on them)
        Rng rng(*seed, "fake-dropout", {static_cast<std::uint64_t>(s)});
        for (int k = 0; k < kJoints; ++k) x[k] = rng.uniform() < 0.2 ? 0.0f : x[k] / 0.8f;
      }
      for (int p = 0; p < kPixels; ++p) {
        const float* w = w_.data() + static_cast<std::size_t>(p) * kIn;
        float y = 0;
        for (int k = 0; k < kIn; ++k) y += w[k] * x[k];
        const float e = y - b.flow[s * kPixels + p];
        t.main_se += static_cast<double>(e) * e;
        if (grads)
          for (int k = 0; k < kIn; ++k)
            grads[static_cast<std::size_t>(p) * kIn + k] += 2 * e * x[k];
      }
    }
    t.aux_se = {t.main_se, 2 * t.main_se, 3 * t.main_se};
    t.total = t.main_se;
    t.miw_sum = {0.2 * b.size, 0.3 * b.size, 0.5 * b.size};
    t.count = b.size;
    return t;
  }
  std::vector<float> w_;
};

// Raw (unscaled, degrees) samples: commands uniform within the joint limits, joints near
// them, flow a linear function of the scaled commands plus a little noise.
// ramp = true: flow = 0.1 * u_0 * column / 32 instead (one command drives a horizontal ramp:
// a rank-1 target the full model learns in a few hundred steps).
inline SampleSet learnable_set(std::int64_t n, std::uint64_t seed, bool ramp = false) {
  SampleSet s;
  s.resize(n);
  Rng rng(seed, "learnable");
  const auto& lo = robot::kJointMinDeg;
  const auto& hi = robot::kJointMaxDeg;
  for (std::int64_t i = 0; i < n; ++i) {
    float u[kJoints];
    for (int k = 0; k < kJoints; ++k) {
      u[k] = static_cast<float>(rng.uniform());
      s.commands[static_cast<std::size_t>(i * kJoints + k)] = lo[k] + u[k] * (hi[k] - lo[k]);
      s.joints[static_cast<std::size_t>(i * kJoints + k)] =
          lo[k] + static_cast<float>(rng.uniform()) * (hi[k] - lo[k]);
    }
    for (int p = 0; p < kPixels; ++p) {
      const auto at = static_cast<std::size_t>(i * kPixels + p);
      s.image[at] = static_cast<std::uint8_t>(rng.below(256));
      s.flow[at] = (ramp ? 0.1f * u[0] * static_cast<float>(p % 32) / 32
                         : 0.2f * u[p % kJoints] * static_cast<float>(p) / kPixels) +
                   0.002f * static_cast<float>(rng.uniform());
    }
  }
  return s;
}

// Mean squared error per pixel of predicting each pixel's training mean on `test`.
inline double mean_flow_loss(const SampleSet& train, const SampleSet& test) {
  std::vector<double> mean(kPixels, 0.0);
  for (std::int64_t i = 0; i < train.count; ++i)
    for (int p = 0; p < kPixels; ++p)
      mean[p] += train.flow[static_cast<std::size_t>(i * kPixels + p)];
  for (auto& m : mean) m /= static_cast<double>(train.count);
  double se = 0;
  for (std::int64_t i = 0; i < test.count; ++i)
    for (int p = 0; p < kPixels; ++p) {
      const double e = test.flow[static_cast<std::size_t>(i * kPixels + p)] - mean[p];
      se += e * e;
    }
  return se / (static_cast<double>(test.count) * kPixels);
}

}  // namespace efference::train::testing
