#include "flow/gray_image.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace efference::flow {
namespace {

int clamp_index(int i, int n) { return std::clamp(i, 0, n - 1); }

std::vector<double> gaussian_kernel(double sigma) {
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> k(2 * r + 1);
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += k[i + r] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& v : k) v /= sum;
  return k;
}

}  // namespace

GrayImage from_u8(const std::uint8_t* src, int w, int h) {
  GrayImage g(w, h);
  for (std::size_t i = 0; i < g.pixels.size(); ++i) g.pixels[i] = src[i] / 255.0;
  return g;
}

GrayImage gaussian_blur(const GrayImage& img, double sigma) {
  if (sigma <= 0) return img;
  const std::vector<double> k = gaussian_kernel(sigma);
  const int r = static_cast<int>(k.size() / 2), w = img.width, h = img.height;
  GrayImage tmp(w, h), out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int i = -r; i <= r; ++i) s += k[i + r] * img.at(clamp_index(x + i, w), y);
      tmp.at(x, y) = s;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int i = -r; i <= r; ++i) s += k[i + r] * tmp.at(x, clamp_index(y + i, h));
      out.at(x, y) = s;
    }
  return out;
}

GrayImage halve(const GrayImage& img) {
  // sigma = 1 / sqrt(2 * 0.5): the usual anti-alias blur for a factor-2 reduction.
  const GrayImage b = gaussian_blur(img, 1.0);
  GrayImage out((img.width + 1) / 2, (img.height + 1) / 2);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) out.at(x, y) = sample(b, 2 * x + 0.5, 2 * y + 0.5);
  return out;
}

double sample(const GrayImage& img, double x, double y) {
  const int w = img.width, h = img.height;
  x = std::clamp(x, 0.0, static_cast<double>(w - 1));
  y = std::clamp(y, 0.0, static_cast<double>(h - 1));
  const int x0 = std::min(static_cast<int>(x), w - 1), y0 = std::min(static_cast<int>(y), h - 1);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const double fx = x - x0, fy = y - y0;
  const double top = img.at(x0, y0) + fx * (img.at(x1, y0) - img.at(x0, y0));
  const double bottom = img.at(x0, y1) + fx * (img.at(x1, y1) - img.at(x0, y1));
  return top + fy * (bottom - top);
}

double sample_cubic(const GrayImage& img, double x, double y) {
  const int w = img.width, h = img.height;
  x = std::clamp(x, 0.0, static_cast<double>(w - 1));
  y = std::clamp(y, 0.0, static_cast<double>(h - 1));
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  // Keys' weights for the taps at offsets -1, 0, 1, 2 from t in [0, 1).
  auto weights = [](double t, double* k) {
    const double t2 = t * t, t3 = t2 * t;
    k[0] = -0.5 * t3 + t2 - 0.5 * t;
    k[1] = 1.5 * t3 - 2.5 * t2 + 1.0;
    k[2] = -1.5 * t3 + 2.0 * t2 + 0.5 * t;
    k[3] = 0.5 * t3 - 0.5 * t2;
  };
  double kx[4], ky[4];
  weights(fx, kx);
  weights(fy, ky);
  double s = 0;
  for (int j = 0; j < 4; ++j) {
    const int yy = clamp_index(y0 - 1 + j, h);
    double row = 0;
    for (int i = 0; i < 4; ++i) row += kx[i] * img.at(clamp_index(x0 - 1 + i, w), yy);
    s += ky[j] * row;
  }
  return s;
}

GrayImage derivative_x(const GrayImage& img) {
  const int w = img.width, h = img.height;
  GrayImage d(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      auto p = [&](int dx) { return img.at(clamp_index(x + dx, w), y); };
      d.at(x, y) = (p(-2) - 8 * p(-1) + 8 * p(1) - p(2)) / 12.0;
    }
  return d;
}

GrayImage derivative_y(const GrayImage& img) {
  const int w = img.width, h = img.height;
  GrayImage d(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      auto p = [&](int dy) { return img.at(x, clamp_index(y + dy, h)); };
      d.at(x, y) = (p(-2) - 8 * p(-1) + 8 * p(1) - p(2)) / 12.0;
    }
  return d;
}

}  // namespace efference::flow
