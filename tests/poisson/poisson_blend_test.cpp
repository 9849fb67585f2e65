#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "flow/synthetic.hpp"
#include "poisson/poisson_blend.hpp"

namespace efference::poisson {
namespace {

constexpr int kW = 40, kH = 30;

std::vector<double> as_double(const std::vector<std::uint8_t>& img) {
  return std::vector<double>(img.begin(), img.end());
}

// A blob of mask pixels, away from the image border unless `touch_border`.
std::vector<std::uint8_t> blob_mask(bool touch_border) {
  std::vector<std::uint8_t> m(kW * kH, 0);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double cx = touch_border ? 2 : 18, cy = touch_border ? 25 : 14;
      if (std::hypot((x - cx) / 1.4, y - cy) < 8) m[y * kW + x] = 1;
    }
  return m;
}

double max_diff_inside(const std::vector<double>& a, const std::vector<double>& b,
                       const std::vector<std::uint8_t>& mask) {
  double d = 0;
  for (std::size_t p = 0; p < a.size(); ++p)
    if (mask[p]) d = std::max(d, std::abs(a[p] - b[p]));
  return d;
}

TEST(PoissonBlend, AFrameBlendedIntoItselfIsTheIdentity) {
  const std::vector<double> frame = as_double(flow::shifted_texture(kW, kH, 0.3, 0.1));
  for (bool border : {false, true}) {
    const auto mask = blob_mask(border);
    std::vector<double> out(frame.size());
    BlendStats st;
    poisson_blend(frame.data(), frame.data(), mask.data(), kW, kH, out.data(), &st);
    EXPECT_GT(st.unknowns, 100);
    EXPECT_LT(st.relative_residual, 1e-8);
    for (std::size_t p = 0; p < frame.size(); ++p)
      ASSERT_NEAR(out[p], frame[p], 1e-9) << "pixel " << p << (border ? " (mask on border)" : "");
  }
  // 8-bit: the same bytes.
  const auto frame8 = flow::shifted_texture(kW, kH, 0.3, 0.1), mask = blob_mask(false);
  std::vector<std::uint8_t> out8(frame8.size());
  poisson_blend(frame8.data(), frame8.data(), mask.data(), kW, kH, out8.data());
  EXPECT_EQ(out8, frame8);
}

// The attenuation case: the frame shows an object over a flat surface of value c, the
// background is the flat surface; inside a mask that covers the object (the frame is c on
// the mask's boundary) the blend is c, so the object is gone without a seam.
TEST(PoissonBlend, AConstantBackgroundGivesThatConstantInsideTheMask) {
  const double c = 97.0;
  const auto mask = blob_mask(false);
  std::vector<double> frame(kW * kH, c), background(kW * kH, c);
  const auto texture = as_double(flow::shifted_texture(kW, kH, 0, 0));
  for (int y = 10; y < 19; ++y)
    for (int x = 14; x < 23; ++x) frame[y * kW + x] = texture[y * kW + x];  // the object
  ASSERT_TRUE(mask[10 * kW + 14] && mask[18 * kW + 22]) << "the mask must cover the object";
  std::vector<double> out(frame.size());
  BlendStats st;
  poisson_blend(frame.data(), background.data(), mask.data(), kW, kH, out.data(), &st);
  EXPECT_LT(st.relative_residual, 1e-8);
  EXPECT_LT(max_diff_inside(out, background, mask), 1e-9);
  for (std::size_t p = 0; p < frame.size(); ++p)
    if (!mask[p]) {
      ASSERT_EQ(out[p], frame[p]) << "outside the mask the frame is kept";
    }
}

// With no guidance (constant background) the blend is the harmonic interpolant of the
// frame around the mask; a linear ramp is harmonic, so a ramp frame is reproduced, not
// flattened to the background's constant. And only gradients of the background count:
// adding a constant to it changes nothing.
TEST(PoissonBlend, KeepsTheFrameAtTheSeamAndOnlyTheBackgroundsGradients) {
  const auto mask = blob_mask(false);
  std::vector<double> ramp(kW * kH), flat(kW * kH, 200.0);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) ramp[y * kW + x] = 20.0 + 3.0 * x - 1.5 * y;
  std::vector<double> out(ramp.size());
  poisson_blend(ramp.data(), flat.data(), mask.data(), kW, kH, out.data());
  EXPECT_LT(max_diff_inside(out, ramp, mask), 1e-9);

  const auto texture = as_double(flow::shifted_texture(kW, kH, 0, 0));
  std::vector<double> frame(kW * kH, 50.0), bright(texture), expect(kW * kH);
  for (double& v : bright) v += 40.0;
  poisson_blend(frame.data(), texture.data(), mask.data(), kW, kH, expect.data());
  poisson_blend(frame.data(), bright.data(), mask.data(), kW, kH, out.data());
  EXPECT_LT(max_diff_inside(out, expect, mask), 1e-9);
  // The texture's structure arrives inside the mask (it is not the harmonic fill of 50).
  EXPECT_GT(max_diff_inside(expect, frame, mask), 10.0);
}

TEST(PoissonBlend, EmptyAndFullMasks) {
  const auto frame = flow::shifted_texture(kW, kH, 0, 0),
             background = flow::shifted_texture(kW, kH, 5, 3);
  std::vector<std::uint8_t> none(kW * kH, 0), all(kW * kH, 255), out(kW * kH);
  BlendStats st;
  poisson_blend(frame.data(), background.data(), none.data(), kW, kH, out.data(), &st);
  EXPECT_EQ(out, frame);
  EXPECT_EQ(st.unknowns, 0);
  poisson_blend(frame.data(), background.data(), all.data(), kW, kH, out.data(), &st);
  EXPECT_EQ(out, background);
  EXPECT_EQ(st.unknowns, kW * kH);
}

}  // namespace
}  // namespace efference::poisson
