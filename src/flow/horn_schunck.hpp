#pragma once
// The linear system of one warping step of Horn-Schunck flow: with the current flow (u, v),
// the increments (du, dv) minimise
//
//   sum_p c_p (Ix du + Iy dv + It)^2
//     + alpha^2 sum_{p~q} ((u + du)_p - (u + du)_q)^2 + ((v + dv)_p - (v + dv)_q)^2
//     + damping sum_p (du_p^2 + dv_p^2)
//
// over 4-neighbour pairs p~q, where It is the second frame warped by the flow minus the
// first, Ix and Iy the mean of both frames' derivatives, and c_p is 0 where the warped
// position leaves the image (no data there, the smoothness term fills in). Setting the
// gradient to zero gives a symmetric positive-definite system in 2 unknowns per pixel,
// du at 2p and dv at 2p + 1.
#include <vector>

#include "flow/gray_image.hpp"
#include "poisson/sparse_matrix.hpp"

namespace efference::flow {

struct HornSchunckWeights {
  double alpha = 0.0;
  // Keeps the system positive definite where the image has no texture (a flat region
  // leaves the increments' constants undetermined); small enough against the data term of
  // any visible texture that it does not bias the increment.
  double damping = 0.0;
};

struct LinearSystem {
  poisson::SparseSymmetric a;
  std::vector<double> b;
};

// prev, next: one pyramid level of both frames; u, v: current flow at that level (pixels).
// The pattern depends only on the image size, so every call for one size shares an
// analysis.
LinearSystem horn_schunck_system(const GrayImage& prev, const GrayImage& next,
                                 const std::vector<double>& u, const std::vector<double>& v,
                                 const HornSchunckWeights& weights);

}  // namespace efference::flow
