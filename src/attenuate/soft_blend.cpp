#include "attenuate/soft_blend.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "nn/model.hpp"
#include "poisson/poisson_blend.hpp"
#include "vision/attenuate.hpp"

namespace efference::attenuate {

void SoftStats::add(const SoftStats& o) {
  regions += o.regions;
  unknowns += o.unknowns;
  max_residual = std::max(max_residual, o.max_residual);
}

void weighted_blend(const std::uint8_t* frame, const std::uint8_t* background, const float* up,
                    std::size_t n, float threshold, float scale, std::uint8_t* out) {
  const float inv = 1.0f / (scale - threshold);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(up[i] > threshold)) {
      out[i] = frame[i];
      continue;
    }
    const float a = std::min((up[i] - threshold) * inv, 1.0f);
    const float f = frame[i], g = background[i];
    out[i] = static_cast<std::uint8_t>(std::clamp(std::nearbyint(f + a * (g - f)), 0.0f, 255.0f));
  }
}

bool soft_attenuate(const Condition& c, const std::uint8_t* frame, const std::uint8_t* background,
                    int w, int h, const float* pred32, float threshold, std::uint8_t* out,
                    SoftScratch& s, SoftStats* stats, const std::uint8_t* wanted) {
  if (!c.soft()) throw std::invalid_argument("soft_attenuate: " + c.name + " is not soft");
  const std::size_t n = static_cast<std::size_t>(w) * h;
  s.up.resize(n);
  // vision::attenuate's resize and comparison, so the mask is MIW's bit for bit.
  vision::resize_bilinear(pred32, nn::kImage, nn::kImage, s.up.data(), w, h);
  if (c.blend == Blend::Weighted) {
    weighted_blend(frame, background, s.up.data(), n, threshold, c.soft_scale, out);
    return std::any_of(s.up.begin(), s.up.end(), [&](float v) { return v > threshold; });
  }
  s.mask.resize(n);
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) any |= (s.mask[i] = s.up[i] > threshold);
  poisson::BlendStats st;
  poisson::poisson_blend(frame, background, s.mask.data(), w, h, out, &st, wanted);
  if (stats) stats->add({st.regions, st.unknowns, st.relative_residual});
  return any;
}

}  // namespace efference::attenuate
