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
  if (!made_) {
    out_.resize(static_cast<std::size_t>(width_) * height_);
    vision::attenuate(frame_, background_, width_, height_, pred_, threshold_, out_.data());
    made_ = true;
  }
  return out_[p] != frame_[p];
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

bool SparseMask::evaluate(const float* pred32, std::span<const std::uint32_t> pixels,
                          ExactMask& exact, std::vector<std::uint64_t>& bits) const {
  bits.assign((pixels.size() + 63) / 64, 0);
  bool any = false;
  for (std::size_t j = 0; j < pixels.size(); ++j) {
    const std::uint32_t p = pixels[j];
    const Tap& ty = ty_[p / static_cast<std::uint32_t>(width_)];
    const Tap& tx = tx_[p % static_cast<std::uint32_t>(width_)];
    const float a = pred32[ty.i0 * kIn + tx.i0], b = pred32[ty.i0 * kIn + tx.i1];
    const float c = pred32[ty.i1 * kIn + tx.i0], d = pred32[ty.i1 * kIn + tx.i1];
    const float top = a * (1 - tx.w) + b * tx.w;
    const float bot = c * (1 - tx.w) + d * tx.w;
    const float v = top * (1 - ty.w) + bot * ty.w;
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
