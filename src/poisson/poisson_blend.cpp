#include "poisson/poisson_blend.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "poisson/cholmod_solver.hpp"
#include "poisson/sparse_matrix.hpp"

namespace efference::poisson {

namespace {

// The mask's 4-connected regions, each as its pixels in raster order (so a region's system
// is numbered the same way whatever else the mask holds). Regions are listed in the raster
// order of their first pixel.
std::vector<std::vector<std::uint32_t>> mask_regions(const std::uint8_t* mask, int w, int h) {
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<std::uint8_t> seen(n, 0);
  std::vector<std::vector<std::uint32_t>> regions;
  std::vector<std::uint32_t> stack;
  for (std::size_t start = 0; start < n; ++start) {
    if (!mask[start] || seen[start]) continue;
    std::vector<std::uint32_t>& r = regions.emplace_back();
    seen[start] = 1;
    stack.assign(1, static_cast<std::uint32_t>(start));
    while (!stack.empty()) {
      const std::uint32_t p = stack.back();
      stack.pop_back();
      r.push_back(p);
      const int x = static_cast<int>(p % static_cast<std::uint32_t>(w));
      const int y = static_cast<int>(p / static_cast<std::uint32_t>(w));
      const auto visit = [&](int qx, int qy) {
        const std::size_t q = static_cast<std::size_t>(qy) * w + qx;
        if (mask[q] && !seen[q]) seen[q] = 1, stack.push_back(static_cast<std::uint32_t>(q));
      };
      if (x > 0) visit(x - 1, y);
      if (x < w - 1) visit(x + 1, y);
      if (y > 0) visit(x, y - 1);
      if (y < h - 1) visit(x, y + 1);
    }
    std::sort(r.begin(), r.end());
  }
  return regions;
}

// Solves one region; `index` holds -1 for every pixel on entry and on return.
void solve_region(const double* frame, const double* background, int w, int h,
                  const std::vector<std::uint32_t>& region, std::vector<std::int64_t>& index,
                  CholmodSolver& solver, double* out, BlendStats& st) {
  const auto unknowns = static_cast<std::int64_t>(region.size());
  for (std::int64_t i = 0; i < unknowns; ++i) index[region[static_cast<std::size_t>(i)]] = i;
  SymmetricBuilder builder(unknowns);
  builder.reserve(3 * static_cast<std::size_t>(unknowns));
  std::vector<double> b(static_cast<std::size_t>(unknowns), 0.0);
  bool boundary = false;
  for (std::int64_t i = 0; i < unknowns; ++i) {
    const std::uint32_t p = region[static_cast<std::size_t>(i)];
    const int x = static_cast<int>(p % static_cast<std::uint32_t>(w));
    const int y = static_cast<int>(p / static_cast<std::uint32_t>(w));
    int degree = 0;
    const auto neighbour = [&](int qx, int qy) {
      const std::size_t q = static_cast<std::size_t>(qy) * w + qx;
      ++degree;
      b[i] += background[p] - background[q];
      if (index[q] < 0)
        b[i] += frame[q], boundary = true;
      else if (index[q] > i)  // each coupling once, from its lower index
        builder.add(i, index[q], -1.0);
    };
    if (x > 0) neighbour(x - 1, y);
    if (x < w - 1) neighbour(x + 1, y);
    if (y > 0) neighbour(x, y - 1);
    if (y < h - 1) neighbour(x, y + 1);
    builder.add(i, i, degree);
  }
  if (!boundary) {
    // Only the whole image has no pixel outside it: nothing fixes the constant.
    for (std::uint32_t p : region) out[p] = background[p];
  } else {
    const SparseSymmetric a = builder.build();
    solver.factorize(a);
    const std::vector<double> f = solver.solve(b);
    st.relative_residual = std::max(st.relative_residual, relative_residual(a, f, b));
    for (std::int64_t i = 0; i < unknowns; ++i)
      out[region[static_cast<std::size_t>(i)]] = f[static_cast<std::size_t>(i)];
  }
  st.unknowns += unknowns;
  ++st.regions;
  for (std::uint32_t p : region) index[p] = -1;
}

}  // namespace

void poisson_blend(const double* frame, const double* background, const std::uint8_t* mask, int w,
                   int h, double* out, BlendStats* stats, const std::uint8_t* wanted) {
  if (w < 1 || h < 1)
    throw std::invalid_argument("poisson_blend: empty image " + std::to_string(w) + "x" +
                                std::to_string(h));
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const auto regions = mask_regions(mask, w, h);
  BlendStats local;
  // The frame is read at every region's boundary, so the solutions go to a copy when out
  // aliases it.
  std::vector<double> copy;
  const double* f = frame;
  if (out == frame && !regions.empty()) copy.assign(frame, frame + n), f = copy.data();
  if (out != frame) std::copy(frame, frame + n, out);
  if (!regions.empty()) {
    std::vector<std::int64_t> index(n, -1);
    CholmodSolver solver;
    for (const auto& r : regions) {
      if (wanted && std::none_of(r.begin(), r.end(), [&](std::uint32_t p) { return wanted[p]; }))
        continue;
      solve_region(f, background, w, h, r, index, solver, out, local);
    }
  }
  if (stats) *stats = local;
}

void poisson_blend(const std::uint8_t* frame, const std::uint8_t* background,
                   const std::uint8_t* mask, int w, int h, std::uint8_t* out, BlendStats* stats,
                   const std::uint8_t* wanted) {
  const std::size_t n = static_cast<std::size_t>(std::max(w, 0)) * std::max(h, 0);
  std::vector<double> f(frame, frame + n), g(background, background + n), r(n);
  poisson_blend(f.data(), g.data(), mask, w, h, r.data(), stats, wanted);
  for (std::size_t p = 0; p < n; ++p)
    out[p] = mask[p] ? static_cast<std::uint8_t>(std::clamp(std::nearbyint(r[p]), 0.0, 255.0))
                     : frame[p];
}

}  // namespace efference::poisson
