#pragma once
// The soft attenuations (the paper's conclusions ask for partial attenuation).
// Both take the MIW prediction and binarise it as vision::attenuate does (the same bilinear
// resize to the detection resolution, the same `> threshold`), so they edit where MIW's
// paste would and nowhere else; only what goes into the masked pixels differs:
//
//   soft_poisson   poisson::poisson_blend over the mask: the background's gradients inside,
//                  the frame's values on the mask's boundary (Dirichlet), one sparse
//                  Laplacian system per 4-connected region of the mask, solved with CHOLMOD.
//                  The arm is replaced by the background's structure at the brightness of
//                  what surrounds it, without the seam a paste leaves.
//   soft_weighted  out = (1 - a) frame + a background, rounded, with
//                  a = clamp((up - t) / (s - t), 0, 1) for the resized prediction up, the
//                  threshold t and the scale s (detect.soft_scale, default kSoftScale =
//                  0.01: 10 times the reference threshold, about half a 32x32 pixel of
//                  motion after flow_scale 52). a is 0 at the threshold, so the mask's edge
//                  has no step, and 1 where the prediction is confident.
//
// One function makes both images for both detection paths, so a crop of the image the
// board-crop path makes has the bytes of the whole-image path's.
#include <cstdint>
#include <vector>

#include "attenuate/conditions.hpp"

namespace efference::attenuate {

struct SoftStats {
  std::int64_t regions = 0, unknowns = 0;  // soft_poisson: systems solved, their unknowns
  double max_residual = 0;                 // the largest relative residual of those solves
  void add(const SoftStats& o);
};

// Per-thread buffers.
struct SoftScratch {
  std::vector<float> up;
  std::vector<std::uint8_t> mask;
};

// out (h, w) = frame t+1 under condition c (c.soft()), from the 32x32 prediction pred32.
// `wanted` (soft_poisson only; null: the whole image): only the mask's regions that reach a
// pixel with wanted != 0 are solved; the others keep the frame. The regions are independent
// systems, so the wanted pixels get the whole image's bytes. Returns whether the mask is
// non-empty.
bool soft_attenuate(const Condition& c, const std::uint8_t* frame, const std::uint8_t* background,
                    int w, int h, const float* pred32, float threshold, std::uint8_t* out,
                    SoftScratch& scratch, SoftStats* stats = nullptr,
                    const std::uint8_t* wanted = nullptr);

// soft_weighted's mix on given resized values (tests; soft_attenuate uses it).
void weighted_blend(const std::uint8_t* frame, const std::uint8_t* background, const float* up,
                    std::size_t n, float threshold, float scale, std::uint8_t* out);

}  // namespace efference::attenuate
