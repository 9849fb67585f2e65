#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>
#include <vector>

#include "vision/farneback.hpp"

namespace efference::vision {
namespace {

constexpr int kN = 32;

// A textured square (a smooth blob pattern, so Farneback has gradients to fit) at (x0, y0)
// on a flat background.
std::vector<std::uint8_t> square_image(double x0, double y0, int side = 10) {
  std::vector<std::uint8_t> img(kN * kN, 60);
  for (int y = 0; y < kN; ++y)
    for (int x = 0; x < kN; ++x) {
      const double u = x - x0, v = y - y0;
      if (u >= 0 && u < side && v >= 0 && v < side)
        img[y * kN + x] =
            static_cast<std::uint8_t>(150 + 80 * std::sin(0.9 * u) * std::cos(0.7 * v));
    }
  return img;
}

TEST(Flow, DefaultsAreTheReferenceParameters) {
  const FarnebackParams p;
  EXPECT_EQ(p.pyr_scale, 0.5);
  EXPECT_EQ(p.levels, 3);
  EXPECT_EQ(p.winsize, 5);
  EXPECT_EQ(p.iterations, 3);
  EXPECT_EQ(p.poly_n, 5);
  EXPECT_EQ(p.poly_sigma, 0.9);
  EXPECT_EQ(p.flags, 0);
}

TEST(Flow, MovingSquareHighAtSquareZeroElsewhere) {
  pin_opencv_threads();
  const auto a = square_image(8, 9), b = square_image(10, 10);  // moves (2, 1) px
  std::vector<float> mag(kN * kN);
  farneback_magnitude(a.data(), b.data(), kN, kN, FarnebackParams{}, 52.0f, mag.data());
  double inside = 0;
  int n_inside = 0;
  float far_max = 0;
  for (int y = 0; y < kN; ++y)
    for (int x = 0; x < kN; ++x) {
      const float m = mag[y * kN + x];
      ASSERT_TRUE(std::isfinite(m));
      ASSERT_GE(m, 0.0f);
      if (x >= 10 && x < 18 && y >= 10 && y < 19) {
        inside += m;
        ++n_inside;
      }
      // Farther than Farneback's support (window 5 on three levels) from both squares.
      const bool far = x < 2 || y < 2 || x >= 28 || y >= 28;
      if (far) far_max = std::max(far_max, m);
    }
  const double true_mag = std::sqrt(5.0) / 52.0;
  EXPECT_GT(inside / n_inside, 0.4 * true_mag) << "flow too small on the moving square";
  EXPECT_LT(inside / n_inside, 2.0 * true_mag) << "flow too large on the moving square";
  EXPECT_LT(far_max, 0.05 * true_mag) << "flow where nothing moves";
}

TEST(Flow, IdenticalFramesGiveZero) {
  const auto a = square_image(8, 9);
  std::vector<float> mag(kN * kN, 1.0f);
  farneback_magnitude(a.data(), a.data(), kN, kN, FarnebackParams{}, 52.0f, mag.data());
  for (float m : mag) ASSERT_LT(m, 1e-6f);
}

// Against OpenCV called directly as the reference's Python did (cv2.calcOpticalFlowFarneback
// then cv2.cartToPolar magnitude / 52).
TEST(Flow, MatchesDirectOpenCvCall) {
  const auto a = square_image(5.5, 12), b = square_image(7, 11);
  std::vector<float> mag(kN * kN);
  farneback_magnitude(a.data(), b.data(), kN, kN, FarnebackParams{}, 52.0f, mag.data());
  cv::Mat fa(kN, kN, CV_8UC1, const_cast<std::uint8_t*>(a.data()));
  cv::Mat fb(kN, kN, CV_8UC1, const_cast<std::uint8_t*>(b.data()));
  cv::Mat flow, parts[2], m, ang;
  cv::calcOpticalFlowFarneback(fa, fb, flow, 0.5, 3, 5, 3, 5, 0.9, 0);
  cv::split(flow, parts);
  cv::cartToPolar(parts[0], parts[1], m, ang);
  for (int y = 0; y < kN; ++y)
    for (int x = 0; x < kN; ++x)
      ASSERT_NEAR(mag[y * kN + x], m.at<float>(y, x) / 52.0f, 1e-6f) << x << "," << y;
}

TEST(Flow, ScaleDividesTheMagnitude) {
  const auto a = square_image(8, 9), b = square_image(10, 10);
  std::vector<float> m52(kN * kN), m13(kN * kN);
  farneback_magnitude(a.data(), b.data(), kN, kN, FarnebackParams{}, 52.0f, m52.data());
  farneback_magnitude(a.data(), b.data(), kN, kN, FarnebackParams{}, 13.0f, m13.data());
  for (int i = 0; i < kN * kN; ++i) ASSERT_NEAR(m13[i], 4.0f * m52[i], 1e-6f * (1 + m13[i]));
}

TEST(Flow, SameBytesOnEveryThread) {
  pin_opencv_threads();
  constexpr int kPairs = 16;
  std::vector<std::vector<std::uint8_t>> frames;
  for (int k = 0; k <= kPairs; ++k) frames.push_back(square_image(4 + 0.7 * k, 6 + 0.4 * k));
  std::vector<float> serial(kPairs * kN * kN), parallel(kPairs * kN * kN);
  for (int k = 0; k < kPairs; ++k)
    farneback_magnitude(frames[k].data(), frames[k + 1].data(), kN, kN, FarnebackParams{}, 52.0f,
                        &serial[k * kN * kN]);
#pragma omp parallel for num_threads(2) schedule(dynamic, 1)
  for (int k = 0; k < kPairs; ++k)
    farneback_magnitude(frames[k].data(), frames[k + 1].data(), kN, kN, FarnebackParams{}, 52.0f,
                        &parallel[k * kN * kN]);
  EXPECT_EQ(serial, parallel);
}

}  // namespace
}  // namespace efference::vision
