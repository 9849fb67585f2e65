// Adam against two hand-computed steps (Keras / TF form), not a convergence run.
#include "train/adam.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace efference::train {
namespace {

// The Keras 2.x formula written out independently in long double.
struct Reference {
  std::array<long double, 3> theta, m{}, v{};
  int t = 0;
  void step(const std::array<long double, 3>& g) {
    ++t;
    const long double lr = 1e-3L, b1 = 0.9L, b2 = 0.999L, eps = 1e-7L;
    const long double lr_t = lr * std::sqrt(1 - std::pow(b2, t)) / (1 - std::pow(b1, t));
    for (int i = 0; i < 3; ++i) {
      m[i] = b1 * m[i] + (1 - b1) * g[i];
      v[i] = b2 * v[i] + (1 - b2) * g[i] * g[i];
      theta[i] -= lr_t * m[i] / (std::sqrt(v[i]) + eps);
    }
  }
};

// Float arithmetic in the optimizer: allow a few float roundings of theta and of the update.
void expect_close(float got, long double want, long double update) {
  const long double tol = 4e-7L * std::fabs(want) + 1e-5L * std::fabs(update);
  EXPECT_NEAR(static_cast<long double>(got), want, tol);
}

TEST(Adam, TwoHandComputedSteps) {
  // The third gradient is tiny: sqrt(v) ~ eps there, where the Keras placement of eps and
  // PyTorch's (on the bias-corrected sqrt(v_hat)) give updates 4x apart.
  std::array<float, 3> p{0.5f, -1.0f, 0.01f};
  const std::array<float, 3> g1{0.1f, -0.2f, 1e-6f}, g2{-0.3f, 0.05f, 2e-6f};
  Reference ref{{0.5L, -1.0L, 0.01L}};
  Adam adam(3);

  std::array<long double, 3> before = ref.theta;
  adam.step(p, g1);
  ref.step({0.1L, -0.2L, 1e-6L});
  // By hand, parameter 0 after step 1: m = 0.1*0.1 = 0.01, v = 0.001*0.01 = 1e-5,
  // lr_t = 1e-3 * sqrt(1 - 0.999) / (1 - 0.9) = 3.16227766e-4,
  // theta = 0.5 - lr_t * 0.01 / (sqrt(1e-5) + 1e-7) = 0.4990000316217766.
  EXPECT_NEAR(static_cast<double>(p[0]), 0.4990000316217766, 1e-7);
  for (int i = 0; i < 3; ++i) expect_close(p[i], ref.theta[i], ref.theta[i] - before[i]);
  EXPECT_EQ(adam.steps(), 1u);

  before = ref.theta;
  // Step 2 feeds the float parameters back through the reference too, as the optimizer does.
  adam.step(p, g2);
  ref.step({-0.3L, 0.05L, 2e-6L});
  for (int i = 0; i < 3; ++i) expect_close(p[i], ref.theta[i], ref.theta[i] - before[i]);
  EXPECT_EQ(adam.steps(), 2u);

  // The PyTorch placement would move parameter 2 by lr * m_hat / (sqrt(v_hat) + eps),
  // ~9.1e-4 in step 1 alone; Keras moves it ~2.4e-4 per step. Check we are on the Keras side.
  EXPECT_GT(p[2], 0.01f - 2 * 5e-4f);
  EXPECT_EQ(adam.m().size(), 3u);
}

TEST(Adam, OneStepCountForTheWholeBuffer) {
  // Two "tensors" in one buffer with the same gradients must get the same update: the bias
  // correction of the second block is not a step behind the first.
  std::array<float, 6> p{1, 2, 3, 1, 2, 3};
  const std::array<float, 6> g{0.5f, -0.5f, 0.25f, 0.5f, -0.5f, 0.25f};
  Adam adam(6);
  adam.step(p, g);
  adam.step(p, g);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(p[i], p[i + 3]);
  // First step on a large gradient moves each parameter by almost exactly lr.
  Adam fresh(1);
  std::array<float, 1> q{0.0f};
  const std::array<float, 1> big{3.0f};
  fresh.step(q, big);
  EXPECT_NEAR(q[0], -1e-3f, 1e-8f);
}

TEST(Adam, StateRoundTripContinuesIdentically) {
  std::array<float, 3> a{0.1f, 0.2f, 0.3f}, b = a;
  const std::array<float, 3> g{0.3f, -0.1f, 0.7f};
  Adam x(3), y(3);
  x.step(a, g);
  y.set_state(x.steps(), x.m(), x.v());
  b = a;
  x.step(a, g);
  y.step(b, g);
  EXPECT_EQ(a, b);
}

TEST(Adam, ConstructorValidatesArguments) {
  auto message = [](auto make) {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_NE(message([] { Adam(0); }).find("Adam: num_params"), std::string::npos);
  EXPECT_NE(message([] { Adam(3, {.lr = -1}); }).find("Adam: lr"), std::string::npos);
  EXPECT_NE(message([] { Adam(3, {.beta1 = 1.0}); }).find("Adam: beta1"), std::string::npos);
  EXPECT_NE(message([] { Adam(3, {.beta2 = -0.1}); }).find("Adam: beta2"), std::string::npos);
  EXPECT_NE(message([] { Adam(3, {.eps = 0}); }).find("Adam: eps"), std::string::npos);
  std::array<float, 2> p{}, g{};
  Adam ok(3);
  EXPECT_THROW(ok.step(p, g), std::invalid_argument);
}

}  // namespace
}  // namespace efference::train
