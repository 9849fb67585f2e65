#pragma once
// Variational optical flow: Horn-Schunck, coarse to fine over an image pyramid, with
// several warping steps per level. Each step's linear system (flow/horn_schunck.hpp) is
// assembled as a sparse matrix and solved exactly with CHOLMOD, so the answer is the
// minimiser of the linearised energy, not an iteration count's approximation of it.
#include <cstdint>
#include <vector>

#include "flow/flow_field.hpp"
#include "poisson/cholmod_solver.hpp"

namespace efference::flow {

struct VariationalParams {
  double alpha = 0.03;           // smoothness weight, for intensities in [0, 1]
  double damping = 1e-6;         // see HornSchunckWeights
  double presmooth_sigma = 0.8;  // Gaussian on both frames before the pyramid (pixels)
  int max_levels = 5;            // pyramid levels including full size
  int min_size = 8;              // no level narrower or lower than this (pixels)
  int warps = 3;                 // linearise-and-solve steps per level
};

struct VariationalStats {
  int levels = 0;
  std::int64_t solves = 0;
  // Largest ||A x - b|| / ||b|| over the solves, computed from the assembled matrix, not
  // by the solver.
  double max_relative_residual = 0;
};

// Keeps one solver per pyramid level, so frames of one size share each level's ordering
// and symbolic factorization. Not thread-safe: one object per thread. The result depends
// only on the frames and the parameters (not on what was estimated before).
class VariationalFlow {
 public:
  explicit VariationalFlow(const VariationalParams& params = {});
  // prev, next: (h, w) uint8 gray, row-major. Flow from prev to next at full size.
  FlowField estimate(const std::uint8_t* prev, const std::uint8_t* next, int w, int h);
  const VariationalStats& last_stats() const { return stats_; }
  const VariationalParams& params() const { return params_; }

 private:
  VariationalParams params_;
  std::vector<poisson::CholmodSolver> solvers_;
  VariationalStats stats_;
};

// Pyramid level sizes for a w x h image, full size first.
std::vector<std::pair<int, int>> pyramid_sizes(int w, int h, const VariationalParams& params);

}  // namespace efference::flow
