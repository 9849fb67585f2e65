#include "attenuate/board_crops.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace efference::attenuate {

namespace {
// libapriltag's threshold tile side (apriltag_quad_thresh.c, threshold()).
constexpr int kTile = 4;
}  // namespace

std::vector<BoardCrop> locate_boards(const std::uint8_t* background, int width, int height) {
  markers::MarkerDetector det;
  std::vector<BoardCrop> crops;
  for (const markers::Detection& d : det.detect(background, width, height, width)) {
    double x_lo = d.corners[0][0], x_hi = x_lo, y_lo = d.corners[0][1], y_hi = y_lo;
    for (const auto& c : d.corners) {
      x_lo = std::min(x_lo, c[0]), x_hi = std::max(x_hi, c[0]);
      y_lo = std::min(y_lo, c[1]), y_hi = std::max(y_hi, c[1]);
    }
    // The quad spans the tag's 8 black-bordered cells (tag36h11's width_at_border).
    const double cell = std::max(x_hi - x_lo, y_hi - y_lo) / 8.0;
    const double m = kCropMarginPixels + kCropMarginCells * cell;
    // Outward to the tile grid; the far edge may stop at the image border, where the crop's
    // last partial tile is the whole image's.
    const int x0 = std::max(0, static_cast<int>(std::floor((x_lo - m) / kTile)) * kTile);
    const int y0 = std::max(0, static_cast<int>(std::floor((y_lo - m) / kTile)) * kTile);
    const int x1 = std::min(width, static_cast<int>(std::ceil((x_hi + m) / kTile)) * kTile);
    const int y1 = std::min(height, static_cast<int>(std::ceil((y_hi + m) / kTile)) * kTile);
    crops.push_back({d.id, x0, y0, x1 - x0, y1 - y0});
  }
  if (crops.empty()) throw InputError("locate_boards: the background image shows no marker");
  return crops;
}

bool detect_in_crop(markers::MarkerDetector& det, const std::uint8_t* origin, int stride,
                    const BoardCrop& crop) {
  for (const markers::Detection& d : det.detect(origin, crop.width, crop.height, stride))
    if (d.id == crop.id) return true;
  return false;
}

}  // namespace efference::attenuate
