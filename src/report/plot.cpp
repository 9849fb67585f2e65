#include "report/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace efference::report {

namespace {

cv::Scalar bgr(const std::array<std::uint8_t, 3>& c) { return cv::Scalar(c[2], c[1], c[0]); }

// Tick step of 1, 2 or 5 times a power of ten giving about `n` intervals.
double nice_step(double span, int n) {
  const double raw = span / n;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string tick_label(double v, double step) {
  char b[32];
  if (v == 0) return "0";
  const double a = std::fabs(v);
  if (a >= 1e-3 && a < 1e5 && step >= 1e-3)
    std::snprintf(b, sizeof b, "%.*f", std::max(0, -static_cast<int>(std::floor(std::log10(step)))),
                  v);
  else
    std::snprintf(b, sizeof b, "%.2g", v);
  return b;
}

}  // namespace

std::array<std::uint8_t, 3> palette(int k) {
  static const std::array<std::uint8_t, 3> c[] = {
      {31, 119, 180}, {255, 127, 14},  {44, 160, 44},   {214, 39, 40},  {148, 103, 189},
      {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
  return c[static_cast<std::size_t>(k) % (sizeof c / sizeof c[0])];
}

std::string line_plot_png(const PlotSpec& spec, const std::vector<Series>& series) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Series& s : series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
        y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
      }
  if (!(x0 <= x1)) throw std::invalid_argument("line_plot_png: no finite point to plot");
  const double ymax = std::max(std::fabs(y0), std::fabs(y1));
  if (x1 == x0) x0 -= 0.5, x1 += 0.5;
  // Values apart by less than ticks can resolve at their magnitude are drawn as a constant:
  // a tick step below the doubles' spacing there would never advance.
  if (y1 - y0 <= 1e-9 * ymax) {
    const double d = y0 == 0 ? 1 : std::fabs(y0) * 0.05;
    y0 -= d, y1 += d;
  }
  const double ystep = nice_step(y1 - y0, 5), xstep = nice_step(x1 - x0, 10);
  y0 = std::floor(y0 / ystep) * ystep;
  y1 = std::ceil(y1 / ystep) * ystep;
  // Finite values near the largest double: the axis around them is not.
  for (double v : {y0, y1, y1 - y0, ystep, x1 - x0, xstep})
    if (!std::isfinite(v))
      throw std::invalid_argument("line_plot_png: values too large for an axis (up to " +
                                  tick_label(ymax, 1) + ")");
  const int W = spec.width, H = spec.height;
  const int L = kPlotMarginLeft, R = W - kPlotMarginRight, T = kPlotMarginTop,
            B = H - kPlotMarginBottom;
  const auto px = [&](double x) {
    return L + static_cast<int>(std::lround((x - x0) / (x1 - x0) * (R - L)));
  };
  const auto py = [&](double y) {
    return B - static_cast<int>(std::lround((y - y0) / (y1 - y0) * (B - T)));
  };

  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grid(225, 225, 225);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (double y = y0; y <= y1 + ystep * 1e-9; y += ystep) {
    cv::line(img, {L, py(y)}, {R, py(y)}, grid, 1);
    cv::putText(img, tick_label(y, ystep), {5, py(y) + 5}, font, 0.42, black, 1, cv::LINE_AA);
  }
  for (double x = std::ceil(x0 / xstep) * xstep; x <= x1 + xstep * 1e-9; x += xstep) {
    cv::line(img, {px(x), B}, {px(x), B + 5}, black, 1);
    cv::putText(img, tick_label(x, xstep), {px(x) - 8, B + 22}, font, 0.42, black, 1, cv::LINE_AA);
  }
  cv::rectangle(img, {L, T}, {R, B}, black, 1);
  cv::putText(img, spec.title, {L, T - 14}, font, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, spec.xlabel, {(L + R) / 2 - 30, H - 15}, font, 0.5, black, 1, cv::LINE_AA);
  cv::putText(img, spec.ylabel, {5, T - 14 + 0}, font, 0.45, black, 1, cv::LINE_AA);

  int legend_y = T + 10;
  for (const Series& s : series) {
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) pts.emplace_back(px(s.x[i]), py(s.y[i]));
    const cv::Scalar c = bgr(s.rgb);
    if (pts.size() > 1) cv::polylines(img, pts, false, c, 2, cv::LINE_AA);
    for (const auto& p : pts) cv::circle(img, p, 3, c, cv::FILLED, cv::LINE_AA);
    cv::line(img, {R + 12, legend_y}, {R + 40, legend_y}, c, 3);
    cv::putText(img, s.label, {R + 46, legend_y + 5}, font, 0.45, black, 1, cv::LINE_AA);
    legend_y += 22;
  }
  std::vector<unsigned char> png;
  cv::imencode(".png", img, png);
  return {png.begin(), png.end()};
}

}  // namespace efference::report
