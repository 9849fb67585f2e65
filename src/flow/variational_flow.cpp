#include "flow/variational_flow.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "flow/gray_image.hpp"
#include "flow/horn_schunck.hpp"

namespace efference::flow {
namespace {

// Fine flow from the next coarser level: coarse pixel X sits at fine position 2X + 0.5
// (see halve()), and a displacement doubles in fine pixels.
void upsample(const GrayImage& cu, const GrayImage& cv, int w, int h, std::vector<double>& u,
              std::vector<double>& v) {
  u.assign(static_cast<std::size_t>(w) * h, 0.0);
  v.assign(u.size(), 0.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double X = (x - 0.5) / 2, Y = (y - 0.5) / 2;
      u[static_cast<std::size_t>(y) * w + x] = 2 * sample(cu, X, Y);
      v[static_cast<std::size_t>(y) * w + x] = 2 * sample(cv, X, Y);
    }
}

}  // namespace

std::vector<std::pair<int, int>> pyramid_sizes(int w, int h, const VariationalParams& p) {
  std::vector<std::pair<int, int>> sizes{{w, h}};
  while (static_cast<int>(sizes.size()) < p.max_levels) {
    const int cw = (sizes.back().first + 1) / 2, ch = (sizes.back().second + 1) / 2;
    if (std::min(cw, ch) < p.min_size) break;
    sizes.emplace_back(cw, ch);
  }
  return sizes;
}

VariationalFlow::VariationalFlow(const VariationalParams& params) : params_(params) {
  if (!(params.alpha > 0) || !(params.damping > 0) || params.presmooth_sigma < 0 ||
      params.max_levels < 1 || params.min_size < 1 || params.warps < 1)
    throw std::invalid_argument(
        "VariationalParams: alpha and damping must be > 0, presmooth_sigma >= 0, max_levels, "
        "min_size and warps >= 1");
}

FlowField VariationalFlow::estimate(const std::uint8_t* prev, const std::uint8_t* next, int w,
                                    int h) {
  if (w < 1 || h < 1)
    throw std::invalid_argument("VariationalFlow: empty image " + std::to_string(w) + "x" +
                                std::to_string(h));
  const auto sizes = pyramid_sizes(w, h, params_);
  const int levels = static_cast<int>(sizes.size());
  std::vector<GrayImage> p0{gaussian_blur(from_u8(prev, w, h), params_.presmooth_sigma)};
  std::vector<GrayImage> p1{gaussian_blur(from_u8(next, w, h), params_.presmooth_sigma)};
  for (int l = 1; l < levels; ++l) {
    p0.push_back(halve(p0.back()));
    p1.push_back(halve(p1.back()));
  }
  while (static_cast<int>(solvers_.size()) < levels) solvers_.emplace_back();

  stats_ = VariationalStats{};
  stats_.levels = levels;
  const HornSchunckWeights weights{params_.alpha, params_.damping};
  std::vector<double> u, v;
  GrayImage cu, cv;  // the coarser level's result
  for (int l = levels - 1; l >= 0; --l) {
    const int lw = p0[l].width, lh = p0[l].height;
    if (l == levels - 1) {
      u.assign(static_cast<std::size_t>(lw) * lh, 0.0);
      v.assign(u.size(), 0.0);
    } else {
      upsample(cu, cv, lw, lh, u, v);
    }
    for (int k = 0; k < params_.warps; ++k) {
      const LinearSystem sys = horn_schunck_system(p0[l], p1[l], u, v, weights);
      poisson::CholmodSolver& solver = solvers_[l];
      solver.factorize(sys.a);
      const std::vector<double> x = solver.solve(sys.b);
      stats_.max_relative_residual =
          std::max(stats_.max_relative_residual, poisson::relative_residual(sys.a, x, sys.b));
      ++stats_.solves;
      for (std::size_t p = 0; p < u.size(); ++p) {
        u[p] += x[2 * p];
        v[p] += x[2 * p + 1];
      }
    }
    cu = GrayImage(lw, lh);
    cv = GrayImage(lw, lh);
    cu.pixels = u;
    cv.pixels = v;
  }
  FlowField f;
  f.width = w;
  f.height = h;
  f.u.assign(u.begin(), u.end());
  f.v.assign(v.begin(), v.end());
  return f;
}

}  // namespace efference::flow
