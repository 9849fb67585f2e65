#include "flow/poisson_blend.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "flow/cholmod_solver.hpp"
#include "flow/sparse_matrix.hpp"

namespace efference::flow {

void poisson_blend(const double* frame, const double* background, const std::uint8_t* mask, int w,
                   int h, double* out, BlendStats* stats) {
  if (w < 1 || h < 1)
    throw std::invalid_argument("poisson_blend: empty image " + std::to_string(w) + "x" +
                                std::to_string(h));
  const std::size_t n = static_cast<std::size_t>(w) * h;
  // Unknown index of each mask pixel, in raster order.
  std::vector<std::int64_t> index(n, -1);
  std::int64_t unknowns = 0;
  for (std::size_t p = 0; p < n; ++p)
    if (mask[p]) index[p] = unknowns++;
  BlendStats local;
  local.unknowns = unknowns;
  if (unknowns == static_cast<std::int64_t>(n)) {
    std::copy(background, background + n, out);
  } else if (unknowns > 0) {
    SymmetricBuilder builder(unknowns);
    builder.reserve(3 * static_cast<std::size_t>(unknowns));
    std::vector<double> b(static_cast<std::size_t>(unknowns), 0.0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t p = static_cast<std::size_t>(y) * w + x;
        const std::int64_t i = index[p];
        if (i < 0) continue;
        int degree = 0;
        auto neighbour = [&](int qx, int qy) {
          const std::size_t q = static_cast<std::size_t>(qy) * w + qx;
          ++degree;
          b[i] += background[p] - background[q];
          if (index[q] < 0)
            b[i] += frame[q];
          else if (index[q] > i)  // each coupling once, from its lower index
            builder.add(i, index[q], -1.0);
        };
        if (x > 0) neighbour(x - 1, y);
        if (x < w - 1) neighbour(x + 1, y);
        if (y > 0) neighbour(x, y - 1);
        if (y < h - 1) neighbour(x, y + 1);
        builder.add(i, i, degree);
      }
    const SparseSymmetric a = builder.build();
    CholmodSolver solver;
    solver.factorize(a);
    const std::vector<double> f = solver.solve(b);
    local.relative_residual = relative_residual(a, f, b);
    for (std::size_t p = 0; p < n; ++p) out[p] = index[p] < 0 ? frame[p] : f[index[p]];
  } else if (out != frame) {
    std::copy(frame, frame + n, out);
  }
  if (stats) *stats = local;
}

void poisson_blend(const std::uint8_t* frame, const std::uint8_t* background,
                   const std::uint8_t* mask, int w, int h, std::uint8_t* out, BlendStats* stats) {
  const std::size_t n = static_cast<std::size_t>(std::max(w, 0)) * std::max(h, 0);
  std::vector<double> f(frame, frame + n), g(background, background + n), r(n);
  poisson_blend(f.data(), g.data(), mask, w, h, r.data(), stats);
  for (std::size_t p = 0; p < n; ++p)
    out[p] = static_cast<std::uint8_t>(std::clamp(std::nearbyint(r[p]), 0.0, 255.0));
}

}  // namespace efference::flow
