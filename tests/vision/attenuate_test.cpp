#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/rng.hpp"
#include "vision/attenuate.hpp"

namespace efference::vision {
namespace {

std::vector<float> random_flow(std::uint64_t seed, double p_hot) {
  Rng r(seed, "attenuate-test");
  std::vector<float> f(32 * 32);
  for (float& v : f) v = r.uniform() < p_hot ? static_cast<float>(r.uniform(0.0005, 0.02)) : 0.0f;
  return f;
}

TEST(Attenuate, BilinearMatchesOpenCvResize) {
  const auto f = random_flow(1, 0.3);
  for (auto [w, h] : {std::pair{320, 240}, std::pair{160, 120}, std::pair{37, 53}}) {
    std::vector<float> ours(static_cast<std::size_t>(w) * h);
    resize_bilinear(f.data(), 32, 32, ours.data(), w, h);
    cv::Mat in(32, 32, CV_32FC1, const_cast<float*>(f.data())), ref;
    cv::resize(in, ref, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        ASSERT_NEAR(ours[y * w + x], ref.at<float>(y, x), 1e-6f)
            << w << "x" << h << " at " << x << "," << y;
  }
}

TEST(Attenuate, ReplacesExactlyThePixelsAboveThreshold) {
  constexpr int w = 320, h = 240;
  constexpr float thr = 0.001f;
  const auto f = random_flow(2, 0.1);
  std::vector<std::uint8_t> frame(w * h), bg(w * h), out(w * h);
  for (int i = 0; i < w * h; ++i) {
    frame[i] = static_cast<std::uint8_t>(i % 97 + 100);  // always >= 100
    bg[i] = static_cast<std::uint8_t>(i % 89);           // always < 100
  }
  attenuate(frame.data(), bg.data(), w, h, f.data(), thr, out.data());
  cv::Mat in(32, 32, CV_32FC1, const_cast<float*>(f.data())), up;
  cv::resize(in, up, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  int replaced = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int i = y * w + x;
      const float v = up.at<float>(y, x);
      if (std::abs(v - thr) < 1e-6f) continue;  // too close to call against OpenCV's rounding
      const bool masked = v > thr;
      ASSERT_EQ(out[i], masked ? bg[i] : frame[i]) << x << "," << y;
      replaced += masked;
    }
  EXPECT_GT(replaced, w * h / 20);
  EXPECT_LT(replaced, w * h / 2);
}

TEST(Attenuate, ThresholdIsStrictAndZeroFlowKeepsTheFrame) {
  constexpr int w = 64, h = 48;
  std::vector<std::uint8_t> frame(w * h, 200), bg(w * h, 10), out(w * h);
  std::vector<float> at_thr(32 * 32, 0.001f), zero(32 * 32, 0.0f);
  attenuate(frame.data(), bg.data(), w, h, zero.data(), 0.001f, out.data());
  EXPECT_EQ(out, frame);
  // Flow equal to the threshold everywhere: bilinear of a constant is that constant.
  attenuate(frame.data(), bg.data(), w, h, at_thr.data(), 0.001f, out.data());
  EXPECT_EQ(out, frame);
  std::vector<float> above(32 * 32, 0.0011f);
  attenuate(frame.data(), bg.data(), w, h, above.data(), 0.001f, out.data());
  EXPECT_EQ(out, bg);
  // In place.
  std::vector<std::uint8_t> inplace = frame;
  attenuate(inplace.data(), bg.data(), w, h, above.data(), 0.001f, inplace.data());
  EXPECT_EQ(inplace, bg);
}

}  // namespace
}  // namespace efference::vision
