#include "attenuate/sparse_mask.hpp"

#include <algorithm>
#include <cmath>

#include "nn/model.hpp"
#include "vision/attenuate.hpp"

namespace efference::attenuate {

namespace {
constexpr int kIn = nn::kImage;
// fx, wx in [0, 32) computed with and without a fused multiply-add differ by at most one ulp
// (2^-19); each of the two interpolation levels turns that into at most twice the largest
// input times 2^-19, and its own rounding adds a few ulps of it: under 1e-5 of the largest
// input in all. Twice that is the band where a bit is taken from vision itself.
constexpr float kUncertain = 2e-5f;
}  // namespace

bool ExactMask::at(std::uint32_t p) {
  const auto w = static_cast<std::uint32_t>(width_);
  const auto y = static_cast<std::size_t>(p / w);
  if (!used_) {
    s_.up.resize(static_cast<std::size_t>(width_) * height_);
    s_.made.assign(static_cast<std::size_t>(height_), 0);
    used_ = true;
  }
  float* row = s_.up.data() + y * w;
  if (!s_.made[y]) {
    vision::resize_bilinear_rows(pred_, kIn, kIn, row, width_, height_, static_cast<int>(y),
                                 static_cast<int>(y) + 1);
    s_.made[y] = 1;
  }
  return row[p % w] > threshold_;
}

SparseMask::SparseMask(int width, int height, float threshold)
    : width_(width), threshold_(threshold) {
  // The sampling of vision::resize_bilinear, expression for expression.
  const auto taps = [](int in, int out) {
    std::vector<Tap> t(static_cast<std::size_t>(out));
    const float s = static_cast<float>(in) / out;
    for (int o = 0; o < out; ++o) {
      const float f = std::max((o + 0.5f) * s - 0.5f, 0.0f);
      const int i0 = std::min(static_cast<int>(f), in - 1);
      t[static_cast<std::size_t>(o)] = {i0, std::min(i0 + 1, in - 1), f - i0};
    }
    return t;
  };
  tx_ = taps(kIn, width);
  ty_ = taps(kIn, height);
}

SparseMask::Cover SparseMask::cover(const float* pred32, int x0, int y0, int w, int h) const {
  const auto u = [](int i) { return static_cast<std::size_t>(i); };
  const int c0 = tx_[u(x0)].i0, c1 = tx_[u(x0 + w - 1)].i1;  // taps grow with the pixel
  const int r0 = ty_[u(y0)].i0, r1 = ty_[u(y0 + h - 1)].i1;
  float lo = pred32[r0 * kIn + c0], hi = lo, big = 0;
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) {
      const float v = pred32[r * kIn + c];
      lo = std::min(lo, v), hi = std::max(hi, v), big = std::max(big, std::fabs(v));
    }
  // A resized value lies within kUncertain / 2 * big of [lo, hi]; beyond a further
  // kUncertain * big from the threshold, evaluate() decides by comparison, as here.
  if (hi < threshold_ - 2 * kUncertain * big) return Cover::None;
  if (lo > threshold_ + 2 * kUncertain * big) return Cover::All;
  return Cover::Some;
}

bool SparseMask::evaluate(const float* pred32, std::span<const std::uint32_t> pixels,
                          ExactMask& exact, std::vector<std::uint64_t>& bits) const {
  bits.assign((pixels.size() + 63) / 64, 0);
  bool any = false;
  const auto w = static_cast<std::uint32_t>(width_);
  std::uint32_t row = 0, row_end = 0;  // the current row's pixels [row, row_end)
  const Tap* ty = nullptr;
  const float *top_row = nullptr, *bot_row = nullptr;
  for (std::size_t j = 0; j < pixels.size(); ++j) {
    const std::uint32_t p = pixels[j];
    if (p >= row_end || p < row) {  // a new row
      row = p / w * w, row_end = row + w;
      ty = &ty_[p / w];
      top_row = pred32 + ty->i0 * kIn, bot_row = pred32 + ty->i1 * kIn;
    }
    const Tap& tx = tx_[p - row];
    const float a = top_row[tx.i0], b = top_row[tx.i1];
    const float c = bot_row[tx.i0], d = bot_row[tx.i1];
    const float top = a * (1 - tx.w) + b * tx.w;
    const float bot = c * (1 - tx.w) + d * tx.w;
    const float v = top * (1 - ty->w) + bot * ty->w;
    const float big = std::max({std::fabs(a), std::fabs(b), std::fabs(c), std::fabs(d)});
    const bool on = std::fabs(v - threshold_) <= kUncertain * big ? exact.at(p) : v > threshold_;
    if (on) {
      bits[j / 64] |= std::uint64_t{1} << (j % 64);
      any = true;
    }
  }
  return any;
}

}  // namespace efference::attenuate
