#include "vision/farneback.hpp"

#include <cassert>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/core/ocl.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/version.hpp"

namespace efference::vision {

void pin_opencv_threads() {
  cv::setNumThreads(1);
  cv::ocl::setUseOpenCL(false);
  register_library_version("opencv", CV_VERSION);
}

void farneback_magnitude(const std::uint8_t* prev, const std::uint8_t* next, int w, int h,
                         const FarnebackParams& p, float scale, float* out) {
  assert(w > 0 && h > 0 && scale > 0);
  // Views onto the caller's buffers; OpenCV does not write them.
  const cv::Mat a(h, w, CV_8UC1, const_cast<std::uint8_t*>(prev));
  const cv::Mat b(h, w, CV_8UC1, const_cast<std::uint8_t*>(next));
  // One flow buffer per thread, reused: no allocation per sample after the first.
  thread_local cv::Mat flow;
  cv::calcOpticalFlowFarneback(a, b, flow, p.pyr_scale, p.levels, p.winsize, p.iterations, p.poly_n,
                               p.poly_sigma, p.flags);
  const float inv = 1.0f / scale;
  for (int y = 0; y < h; ++y) {
    const auto* f = flow.ptr<cv::Point2f>(y);
    for (int x = 0; x < w; ++x) out[y * w + x] = std::sqrt(f[x].x * f[x].x + f[x].y * f[x].y) * inv;
  }
}

void farneback_flow(const std::uint8_t* prev, const std::uint8_t* next, int w, int h,
                    const FarnebackParams& p, float* u, float* v) {
  assert(w > 0 && h > 0);
  const cv::Mat a(h, w, CV_8UC1, const_cast<std::uint8_t*>(prev));
  const cv::Mat b(h, w, CV_8UC1, const_cast<std::uint8_t*>(next));
  thread_local cv::Mat flow;
  cv::calcOpticalFlowFarneback(a, b, flow, p.pyr_scale, p.levels, p.winsize, p.iterations, p.poly_n,
                               p.poly_sigma, p.flags);
  for (int y = 0; y < h; ++y) {
    const auto* f = flow.ptr<cv::Point2f>(y);
    for (int x = 0; x < w; ++x) {
      u[y * w + x] = f[x].x;
      v[y * w + x] = f[x].y;
    }
  }
}

}  // namespace efference::vision
