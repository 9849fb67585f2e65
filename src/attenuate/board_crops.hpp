#pragma once
// Board crops: where each marker can be seen in the fixed camera's detection image, and
// detection restricted to there.
//
// The boards do not move and the camera does not either, so a marker can only be found
// where the background image shows it. locate_boards() detects on the background once and
// gives each marker found a crop: the bounding box of its tag's quad, grown by a margin and
// snapped outward to libapriltag's 4-pixel threshold tiles. A board's count in an image is
// whether its id is detected in its crop. The sizes, from libapriltag 3.3:
//  - Each pixel is thresholded against the min/max of the 3x3 tiles (4x4 pixels each)
//    around it. On the image's tile grid, every pixel of a crop but its outer ring of tiles
//    gets the threshold it gets in the whole image.
//  - The decoder samples the tag's white border one cell (1/8 of the quad's side) outside
//    the quad, and edge refinement looks a few pixels to either side of each edge.
// Connected components can still differ: a region connected in the whole image only through
// pixels outside the crop is two regions in the crop. So a crop's answer is not the whole
// image's by construction; EpochDetector checks the agreement on the raw images and `bench
// detect` on attenuated ones.
#include <cstdint>
#include <vector>

#include "markers/detector.hpp"

namespace efference::attenuate {

struct BoardCrop {
  int id = 0;                                 // the marker, 0..markers::kNumMarkers-1
  int x0 = 0, y0 = 0, width = 0, height = 0;  // in pixels of the detection image
};

// Margin around a tag's quad: kCropMarginPixels plus kCropMarginCells cells of its side.
inline constexpr int kCropMarginPixels = 8;
inline constexpr double kCropMarginCells = 1.5;

// One crop per marker detected in the background (gray, rows of `width` bytes), by id.
// Throws InputError if the background shows no marker.
std::vector<BoardCrop> locate_boards(const std::uint8_t* background, int width, int height);

// Whether crop.id is detected in the crop whose first pixel is `origin` (rows of `stride`
// bytes): `image + y0 * stride + x0` for a whole image, or a crop-sized copy.
bool detect_in_crop(markers::MarkerDetector& det, const std::uint8_t* origin, int stride,
                    const BoardCrop& crop);

}  // namespace efference::attenuate
