// The per-epoch figures: one set per experiment present, decodable PNGs of the set size,
// every series drawn in its colour, the same bytes on a rerun, nothing for missing rows.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "common/scratch.hpp"
#include "report/plot.hpp"
#include "report/report.hpp"
#include "synthetic_metrics.hpp"

namespace efference::report {
namespace {

namespace fs = std::filesystem;

int pixels_of(const cv::Mat& img, const std::array<std::uint8_t, 3>& rgb) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const auto& p = img.at<cv::Vec3b>(y, x);
      n += p[0] == rgb[2] && p[1] == rgb[1] && p[2] == rgb[0];
    }
  return n;
}

TEST(Figures, OneSetPerExperimentWithEverySeriesDrawn) {
  efference::testing::TempDir dir("efference-report", "figures");
  const auto rows = metrics::parse_csv(testing::synthetic_metrics(), "s");
  const auto files = write_figures(rows, dir.path);
  ASSERT_FALSE(files.empty());
  for (const char* name : {"markers_exp1.png", "markers_exp4.png", "markers_exp6.png"}) {
    const cv::Mat img = cv::imread((dir.path / "figures" / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << name;
    EXPECT_EQ(img.cols, PlotSpec{}.width);
    EXPECT_EQ(img.rows, PlotSpec{}.height);
    // raw, MIW and WS0..WS5 each in its own palette colour (lines, points and legend).
    for (int k = 0; k < 8; ++k) EXPECT_GT(pixels_of(img, palette(k)), 100) << name << " " << k;
  }
  // The synthetic file has val_loss rows for exps 1, 2, 3 and 6 only: no loss figure for 4.
  EXPECT_TRUE(fs::exists(dir.path / "figures" / "loss_exp1.png"));
  EXPECT_FALSE(fs::exists(dir.path / "figures" / "loss_exp4.png"));
  // Deterministic bytes.
  const std::string first = efference::testing::slurp(dir.path / "figures" / "markers_exp1.png");
  write_figures(rows, dir.path);
  EXPECT_EQ(efference::testing::slurp(dir.path / "figures" / "markers_exp1.png"), first);
}

TEST(Plot, RejectsSeriesWithoutFinitePoints) {
  EXPECT_THROW(line_plot_png({}, {{"a", {0.0}, {std::nan("")}, palette(0)}}),
               std::invalid_argument);
  EXPECT_FALSE(line_plot_png({}, {{"a", {0.0, 1.0}, {2.0, 2.0}, palette(0)}}).empty());
}

// issue 13, item 4: the tick loops never ended for finite values whose axis overflows
// (a loss of 1.7e308 in a single run) or values closer than a tick step can advance.
TEST(Plot, HugeOrNearlyEqualValuesAreRefusedOrDrawnNotAHang) {
  EXPECT_THROW(line_plot_png({}, {{"a", {0.0, 1.0}, {1.7e308, 1.7e308}, palette(0)}}),
               std::invalid_argument);
  EXPECT_THROW(line_plot_png({}, {{"a", {0.0, 1.0}, {-1e308, 1e308}, palette(0)}}),
               std::invalid_argument);
  EXPECT_FALSE(
      line_plot_png({}, {{"a", {0.0, 1.0}, {1.0, std::nextafter(1.0, 2.0)}, palette(0)}}).empty());
  EXPECT_FALSE(line_plot_png({}, {{"a", {0.0, 1.0}, {1e300, 2e300}, palette(0)}}).empty());
}

}  // namespace
}  // namespace efference::report
