#pragma once
// A small line plot rendered with OpenCV's drawing functions into PNG bytes: axes with
// rounded ticks, one polyline (with point marks) per series, a legend. Enough for the
// paper's per-epoch figures; the bytes depend only on the data (no fonts from the system).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace efference::report {

struct Series {
  std::string label;
  std::vector<double> x, y;         // same length; non-finite points are skipped
  std::array<std::uint8_t, 3> rgb;  // line colour
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  int width = 900, height = 540;
};

inline constexpr int kPlotMarginLeft = 90, kPlotMarginRight = 190, kPlotMarginTop = 40,
                     kPlotMarginBottom = 60;

// PNG file contents. Throws std::invalid_argument if no series has a finite point, or if the
// values are finite but too large for an axis around them (near the largest double).
std::string line_plot_png(const PlotSpec& spec, const std::vector<Series>& series);

// Colours for the k-th series (a fixed palette: the paper's blue and orange first).
std::array<std::uint8_t, 3> palette(int k);

}  // namespace efference::report
