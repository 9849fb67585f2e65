#pragma once
// Gradient-domain (Poisson) blending: inside the mask the result has the background's
// gradients, and it meets the frame at the mask's boundary. Pasting the background's
// pixels would leave a seam wherever the two images differ in brightness; this keeps the
// frame's brightness at the seam and only the background's structure inside.
//
// Discretely, for every mask pixel p with 4-neighbours N(p) in the image,
//   |N(p)| f_p - sum_{q in N(p), in mask} f_q
//       = sum_{q in N(p)} (g_p - g_q) + sum_{q in N(p), not in mask} frame_q
// (Dirichlet values from the frame around the mask, no flux across the image border),
// solved with CHOLMOD. Outside the mask the result is the frame.
//
// The system couples only 4-neighbours inside the mask, so it is block diagonal over the
// mask's 4-connected regions. Each region is solved as its own system: a region's result
// then depends on nothing outside it (not even on the floating-point path another region's
// entries would take through one joint factorization), which is what lets attenuation
// solve only the regions a board crop can see and still get the whole image's bytes there.
#include <cstdint>

namespace efference::poisson {

struct BlendStats {
  std::int64_t unknowns = 0;     // mask pixels solved for
  std::int64_t regions = 0;      // 4-connected regions solved, one system each
  double relative_residual = 0;  // the largest ||A f - b|| / ||b|| of the solved systems
};

// frame, background, out: (h, w) row-major; mask: nonzero = replace. out may alias frame.
// A region that covers the whole image leaves no boundary to fix the free constant; the
// result is then the background itself (what pasting it would give).
// `wanted` (null: every region): a region is solved only if one of its pixels has
// wanted != 0; the others keep the frame's values.
void poisson_blend(const double* frame, const double* background, const std::uint8_t* mask, int w,
                   int h, double* out, BlendStats* stats = nullptr,
                   const std::uint8_t* wanted = nullptr);

// The same on 8-bit images; the solution is rounded to nearest and clamped to 0..255.
void poisson_blend(const std::uint8_t* frame, const std::uint8_t* background,
                   const std::uint8_t* mask, int w, int h, std::uint8_t* out,
                   BlendStats* stats = nullptr, const std::uint8_t* wanted = nullptr);

}  // namespace efference::poisson
