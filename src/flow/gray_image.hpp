#pragma once
// Gray images in double precision and the few operations the variational estimator runs on
// them: blur, halving, bilinear and bicubic sampling and derivatives. Written here rather than
// taken from OpenCV because cv::remap quantises sub-pixel positions to 1/32 pixel, which the
// warping steps would see as noise.
#include <cstdint>
#include <vector>

namespace efference::flow {

struct GrayImage {
  int width = 0, height = 0;
  std::vector<double> pixels;  // row-major, row 0 at the top

  GrayImage() = default;
  GrayImage(int w, int h, double fill = 0.0)
      : width(w), height(h), pixels(static_cast<std::size_t>(w) * h, fill) {}
  double& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  double at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

// uint8 gray -> [0, 1].
GrayImage from_u8(const std::uint8_t* src, int w, int h);

// Separable Gaussian (radius ceil(3 sigma)), edge pixels replicated; sigma <= 0 copies.
GrayImage gaussian_blur(const GrayImage& img, double sigma);

// Half size, (w + 1) / 2 by (h + 1) / 2: coarse pixel (X, Y) is the value at fine position
// (2X + 0.5, 2Y + 0.5) after an anti-alias blur, so the coarse grid is the fine grid scaled
// by exactly 2 about the origin corner.
GrayImage halve(const GrayImage& img);

// Bilinear value at (x, y) in pixel coordinates (pixel centres at integers), positions
// outside clamped to the edge.
double sample(const GrayImage& img, double x, double y);

// Bicubic (Keys, a = -0.5) value at (x, y), edge pixels replicated. Warping uses it: bilinear
// interpolation damps a 6-pixel wave by about 10% between pixel centres, which the flow
// would absorb as a bias of a tenth of a pixel.
double sample_cubic(const GrayImage& img, double x, double y);

// d/dx and d/dy with the fourth-order central stencil (1, -8, 0, 8, -1) / 12, edge pixels
// replicated.
GrayImage derivative_x(const GrayImage& img);
GrayImage derivative_y(const GrayImage& img);

}  // namespace efference::flow
