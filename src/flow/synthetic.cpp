#include "flow/synthetic.hpp"

#include <algorithm>
#include <cmath>

namespace efference::flow {

std::vector<std::uint8_t> shifted_texture(int w, int h, double dx, double dy, double scale) {
  // (kx, ky, phase, amplitude): directions spread so every pixel has gradients in two
  // independent directions (no aperture problem), amplitudes summing to 100 grey levels.
  constexpr double waves[][4] = {{0.30, 0.12, 0.0, 30.0},
                                 {-0.10, 0.35, 1.0, 30.0},
                                 {0.70, 0.30, 2.0, 25.0},
                                 {0.40, -0.90, 0.5, 15.0}};
  std::vector<std::uint8_t> img(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double sx = (x - dx) / scale, sy = (y - dy) / scale;
      double g = 128.0;
      for (const auto& k : waves) g += k[3] * std::sin(k[0] * sx + k[1] * sy + k[2]);
      img[static_cast<std::size_t>(y) * w + x] =
          static_cast<std::uint8_t>(std::clamp(std::nearbyint(g), 0.0, 255.0));
    }
  return img;
}

}  // namespace efference::flow
