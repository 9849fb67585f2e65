#include "flow/horn_schunck.hpp"

#include <cassert>
#include <cstdint>

namespace efference::flow {

LinearSystem horn_schunck_system(const GrayImage& prev, const GrayImage& next,
                                 const std::vector<double>& u, const std::vector<double>& v,
                                 const HornSchunckWeights& weights) {
  const int w = prev.width, h = prev.height;
  assert(next.width == w && next.height == h);
  const std::size_t n = static_cast<std::size_t>(w) * h;
  assert(u.size() == n && v.size() == n);
  const GrayImage px = derivative_x(prev), py = derivative_y(prev);
  const GrayImage nx = derivative_x(next), ny = derivative_y(next);
  const double a2 = weights.alpha * weights.alpha;

  poisson::SymmetricBuilder builder(static_cast<std::int64_t>(2 * n));
  builder.reserve(7 * n);
  LinearSystem sys;
  sys.b.assign(2 * n, 0.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * w + x;
      const double wx = x + u[p], wy = y + v[p];
      const bool inside = wx >= 0 && wx <= w - 1 && wy >= 0 && wy <= h - 1;
      double ix = 0, iy = 0, it = 0;
      if (inside) {
        ix = 0.5 * (px.pixels[p] + sample_cubic(nx, wx, wy));
        iy = 0.5 * (py.pixels[p] + sample_cubic(ny, wx, wy));
        it = sample_cubic(next, wx, wy) - prev.pixels[p];
      }
      // Smoothness: the graph Laplacian of the 4-neighbour grid (free edges at the border).
      const int degree = (x > 0) + (x < w - 1) + (y > 0) + (y < h - 1);
      double lap_u = degree * u[p], lap_v = degree * v[p];
      auto neighbour = [&](int qx, int qy) {
        const std::size_t q = static_cast<std::size_t>(qy) * w + qx;
        lap_u -= u[q];
        lap_v -= v[q];
      };
      if (x > 0) neighbour(x - 1, y);
      if (x < w - 1) neighbour(x + 1, y);
      if (y > 0) neighbour(x, y - 1);
      if (y < h - 1) neighbour(x, y + 1);

      const auto iu = static_cast<std::int64_t>(2 * p), iv = iu + 1;
      const double diag = a2 * degree + weights.damping;
      builder.add(iu, iu, ix * ix + diag);
      builder.add(iv, iv, iy * iy + diag);
      builder.add(iu, iv, ix * iy);  // kept when zero: the pattern must not depend on data
      if (x < w - 1) {
        builder.add(iu, iu + 2, -a2);
        builder.add(iv, iv + 2, -a2);
      }
      if (y < h - 1) {
        const auto down = 2 * static_cast<std::int64_t>(w);
        builder.add(iu, iu + down, -a2);
        builder.add(iv, iv + down, -a2);
      }
      sys.b[iu] = -ix * it - a2 * lap_u;
      sys.b[iv] = -iy * it - a2 * lap_v;
    }
  sys.a = builder.build();
  return sys;
}

}  // namespace efference::flow
