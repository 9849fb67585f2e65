#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <vector>

#include "flow/gray_image.hpp"
#include "flow/horn_schunck.hpp"
#include "flow/synthetic.hpp"
#include "flow/variational_flow.hpp"
#include "poisson/cholmod_solver.hpp"

namespace efference::flow {
namespace {

struct Epe {
  double mean = 0, max = 0;
};

// End-point error against a uniform (dx, dy) over pixels at least `border` from the edge
// (near the edge the texture enters or leaves the frame, so the truth is not observable).
Epe end_point_error(const FlowField& f, double dx, double dy, int border) {
  Epe e;
  int n = 0;
  for (int y = border; y < f.height - border; ++y)
    for (int x = border; x < f.width - border; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * f.width + x;
      const double d = std::hypot(f.u[p] - dx, f.v[p] - dy);
      e.mean += d;
      e.max = std::max(e.max, d);
      ++n;
    }
  e.mean /= n;
  return e;
}

FlowField estimate_shift(int w, int h, double dx, double dy, double scale,
                         VariationalStats* stats = nullptr) {
  const auto a = shifted_texture(w, h, 0, 0, scale), b = shifted_texture(w, h, dx, dy, scale);
  VariationalFlow vf;
  FlowField f = vf.estimate(a.data(), b.data(), w, h);
  if (stats) *stats = vf.last_stats();
  return f;
}

// Tolerances: measured 0.012 px mean and 0.037 px max end-point error at 32x32 (0.010 and
// 0.032 for the large shift), bounded at about twice that; warping with bilinear instead of
// bicubic interpolation gave 0.063 / 0.17 and fails them.
constexpr double kMeanEpe = 0.025, kMaxEpe = 0.075;

// Sub-pixel shift at the network's resolution, off a 4-pixel border band.
TEST(VariationalFlow, RecoversASubPixelShiftAt32x32) {
  const double dx = 0.6, dy = -0.4;
  VariationalStats stats;
  const FlowField f = estimate_shift(32, 32, dx, dy, 1.0, &stats);
  const Epe e = end_point_error(f, dx, dy, 4);
  RecordProperty("mean_epe", std::to_string(e.mean));
  RecordProperty("max_epe", std::to_string(e.max));
  EXPECT_LT(e.mean, kMeanEpe);
  EXPECT_LT(e.max, kMaxEpe);
  EXPECT_EQ(stats.levels, 3);
  EXPECT_LT(stats.max_relative_residual, 1e-8);
}

// A shift of several pixels (beyond one linearisation) needs the pyramid and the warps.
TEST(VariationalFlow, RecoversALargeShiftCoarseToFine) {
  const double dx = 3.3, dy = 2.1;
  const int w = 64, h = 48, border = 7;
  VariationalStats stats;
  const FlowField f = estimate_shift(w, h, dx, dy, 1.5, &stats);
  const Epe e = end_point_error(f, dx, dy, border);
  RecordProperty("mean_epe", std::to_string(e.mean));
  RecordProperty("max_epe", std::to_string(e.max));
  EXPECT_LT(e.mean, kMeanEpe);
  EXPECT_LT(e.max, kMaxEpe);
  EXPECT_EQ(stats.levels, 3);
  EXPECT_LT(stats.max_relative_residual, 1e-8);

  // One level and one linearisation cannot follow that far: the test above does not pass
  // by accident of the texture.
  VariationalParams single;
  single.max_levels = 1;
  single.warps = 1;
  VariationalFlow vf(single);
  const auto a = shifted_texture(w, h, 0, 0, 1.5), b = shifted_texture(w, h, dx, dy, 1.5);
  EXPECT_GT(end_point_error(vf.estimate(a.data(), b.data(), w, h), dx, dy, border).mean, 0.5);
}

// The sparse system of a warping step, solved by CHOLMOD, checked with a residual computed
// from the assembled matrix.
TEST(VariationalFlow, SparseSystemSolvedToRelativeResidualBelow1e8) {
  const int w = 48, h = 40;
  const auto a = shifted_texture(w, h, 0, 0), b = shifted_texture(w, h, 0.7, 0.3);
  const GrayImage p = gaussian_blur(from_u8(a.data(), w, h), 0.8);
  const GrayImage q = gaussian_blur(from_u8(b.data(), w, h), 0.8);
  std::vector<double> u(static_cast<std::size_t>(w) * h, 0.2), v(u.size(), -0.1);
  const LinearSystem sys = horn_schunck_system(p, q, u, v, {0.03, 1e-6});
  EXPECT_EQ(sys.a.n, 2 * w * h);
  // Diagonal, u-v coupling, right and lower neighbours of both unknowns.
  EXPECT_EQ(sys.a.stored(), 3 * w * h + 2 * ((w - 1) * h + w * (h - 1)));
  poisson::CholmodSolver s;
  s.factorize(sys.a);
  const std::vector<double> x = s.solve(sys.b);
  const double r = poisson::relative_residual(sys.a, x, sys.b);
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", r);
  RecordProperty("relative_residual", text);
  EXPECT_LT(r, 1e-8);
  // The solution is not trivial (the residual bound would hold for a zero b too).
  double norm = 0;
  for (double e : x) norm += e * e;
  EXPECT_GT(std::sqrt(norm), 1.0);
}

TEST(VariationalFlow, IdenticalFramesGiveExactlyZero) {
  // Farneback reports motion at the right and bottom edges for identical frames; the
  // variational solve has a zero right-hand side there, so its answer is exactly zero.
  const auto a = shifted_texture(40, 30, 0.25, 0.5);
  VariationalFlow vf;
  const FlowField f = vf.estimate(a.data(), a.data(), 40, 30);
  for (std::size_t p = 0; p < f.u.size(); ++p) {
    ASSERT_EQ(f.u[p], 0.0f) << p;
    ASSERT_EQ(f.v[p], 0.0f) << p;
  }
  // A flat frame (no texture anywhere) is solvable thanks to the damping, and still zero.
  const std::vector<std::uint8_t> flat(32 * 32, 90);
  const FlowField g = vf.estimate(flat.data(), flat.data(), 32, 32);
  for (std::size_t p = 0; p < g.u.size(); ++p) ASSERT_EQ(g.u[p], 0.0f) << p;
}

bool same_bytes(const FlowField& a, const FlowField& b) {
  return a.width == b.width && a.height == b.height && a.u.size() == b.u.size() &&
         std::memcmp(a.u.data(), b.u.data(), a.u.size() * sizeof(float)) == 0 &&
         std::memcmp(a.v.data(), b.v.data(), a.v.size() * sizeof(float)) == 0;
}

// Same bytes from a fresh estimator, from one that has already estimated other frames
// (analyses reused), and from estimators running concurrently on two threads.
TEST(VariationalFlow, DeterministicAcrossReuseAndThreads) {
  const int w = 48, h = 36;
  const auto a = shifted_texture(w, h, 0, 0), b = shifted_texture(w, h, 1.2, -0.8);
  const auto c = shifted_texture(w, h, -2.0, 0.5);
  const FlowField ref = VariationalFlow().estimate(a.data(), b.data(), w, h);

  VariationalFlow reused;
  reused.estimate(a.data(), c.data(), w, h);
  reused.estimate(c.data(), b.data(), 32, 32);  // other sizes re-analyse some levels
  EXPECT_TRUE(same_bytes(reused.estimate(a.data(), b.data(), w, h), ref));

  std::vector<FlowField> par(4);
#pragma omp parallel for num_threads(2) schedule(static, 1)
  for (int i = 0; i < 4; ++i) par[i] = VariationalFlow().estimate(a.data(), b.data(), w, h);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(same_bytes(par[i], ref)) << "run " << i;
}

TEST(VariationalFlow, PyramidStopsAtMinSizeAndMaxLevels) {
  const VariationalParams p;  // 5 levels at most, none below 8 pixels
  EXPECT_EQ(pyramid_sizes(32, 32, p),
            (std::vector<std::pair<int, int>>{{32, 32}, {16, 16}, {8, 8}}));
  const auto big = pyramid_sizes(320, 240, p);
  ASSERT_EQ(big.size(), 5u);
  EXPECT_EQ(big.back(), std::make_pair(20, 15));
  EXPECT_EQ(pyramid_sizes(33, 17, p), (std::vector<std::pair<int, int>>{{33, 17}, {17, 9}}));
  VariationalParams bad;
  bad.alpha = 0;
  EXPECT_THROW(VariationalFlow{bad}, std::invalid_argument);
}

TEST(FlowField, MagnitudeAndDirection) {
  FlowField f;
  f.width = 4;
  f.height = 1;
  f.u = {3.0f, 0.0f, -1.0f, -0.0f};
  f.v = {4.0f, 2.0f, 0.0f, -0.0f};
  EXPECT_EQ(magnitude(f), (std::vector<float>{5.0f, 2.0f, 1.0f, 0.0f}));
  EXPECT_EQ(magnitude(f, 2.0f), (std::vector<float>{2.5f, 1.0f, 0.5f, 0.0f}));
  const std::vector<float> d = direction(f);
  EXPECT_FLOAT_EQ(d[0], std::atan2(4.0f, 3.0f));
  EXPECT_FLOAT_EQ(d[1], std::numbers::pi_v<float> / 2);  // straight down the image
  EXPECT_FLOAT_EQ(d[2], std::numbers::pi_v<float>);
  EXPECT_EQ(d[3], 0.0f);  // no motion, no direction (atan2(-0, -0) would be -pi)
}

}  // namespace
}  // namespace efference::flow
