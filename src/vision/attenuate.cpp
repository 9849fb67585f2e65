#include "vision/attenuate.hpp"

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <vector>

#include "robot/robot.hpp"

namespace efference::vision {

// Not inlined, so that no caller compiles its own copy, whose floating-point contraction
// could differ.
[[gnu::noinline]] void resize_bilinear_rows(const float* in, int in_w, int in_h, float* out, int w,
                                            int h, int y_begin, int y_end) {
  assert(in_w > 0 && in_h > 0 && w > 0 && h > 0 && 0 <= y_begin && y_begin <= y_end && y_end <= h);
  const float sx = static_cast<float>(in_w) / w, sy = static_cast<float>(in_h) / h;
  out -= static_cast<std::ptrdiff_t>(y_begin) * w;
  for (int y = y_begin; y < y_end; ++y) {
    const float fy = std::max((y + 0.5f) * sy - 0.5f, 0.0f);
    const int y0 = std::min(static_cast<int>(fy), in_h - 1);
    const int y1 = std::min(y0 + 1, in_h - 1);
    const float wy = fy - y0;
    for (int x = 0; x < w; ++x) {
      const float fx = std::max((x + 0.5f) * sx - 0.5f, 0.0f);
      const int x0 = std::min(static_cast<int>(fx), in_w - 1);
      const int x1 = std::min(x0 + 1, in_w - 1);
      const float wx = fx - x0;
      const float top = in[y0 * in_w + x0] * (1 - wx) + in[y0 * in_w + x1] * wx;
      const float bot = in[y1 * in_w + x0] * (1 - wx) + in[y1 * in_w + x1] * wx;
      out[y * w + x] = top * (1 - wy) + bot * wy;
    }
  }
}

void resize_bilinear(const float* in, int in_w, int in_h, float* out, int w, int h) {
  resize_bilinear_rows(in, in_w, in_h, out, w, h, 0, h);
}

void attenuate(const std::uint8_t* frame_hi, const std::uint8_t* background_hi, int w, int h,
               const float* predicted_flow32, float threshold, std::uint8_t* out) {
  constexpr int k = robot::kImage;
  thread_local std::vector<float> up;
  up.resize(static_cast<std::size_t>(w) * h);
  resize_bilinear(predicted_flow32, k, k, up.data(), w, h);
  for (std::size_t i = 0; i < up.size(); ++i)
    out[i] = up[i] > threshold ? background_hi[i] : frame_hi[i];
}

}  // namespace efference::vision
