#pragma once
// A small deterministic CPU rasterizer: no GPU, no global state, the same bytes on every
// thread. Draws scene primitives with Lambert shading and AprilTag tag36h11 textures on
// the boards, and an object-id buffer for ground truth.
#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "scene/scene.hpp"

namespace efference::render {

struct Frame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> gray;  // row-major, height x width
  std::vector<std::uint16_t> ids;  // object id per pixel (scene::kId*)
  // 1/z of the surface each pixel shows (z along the optical
  // axis, metres), 0 where no primitive covers it; true motion back-projects through it.
  std::vector<float> inv_depth;
};

class Renderer {
 public:
  Renderer(int width, int height);
  // Renders into `out` (resized as needed; no allocation once sized).
  void render(const scene::Scene& scene, const scene::Camera& camera, Frame& out);
  int width() const;
  int height() const;

 private:
  int width_, height_;
  std::vector<float> depth_;
  // tag36h11 textures (10x10 cells incl. the white ring, 0/255),
  // cached per tag id; scratch for per-primitive vertices so rendering does not allocate.
  std::map<int, std::vector<std::uint8_t>> tags_;
  std::vector<double> scratch_;
  const std::vector<std::uint8_t>& tag_texture(int tag_id);
  // The static part of the last scene (boxes with static ids, boards) and the camera, with
  // its rendered buffers: consecutive frames of one world only redraw what moves. The
  // static part is always drawn first into cleared buffers, so a cached frame has the same
  // bytes as a full render. A Renderer is therefore not shared between threads: one each.
  bool cache_valid_ = false;
  std::vector<scene::Box> cache_boxes_, static_boxes_;
  std::vector<scene::MarkerBoard> cache_boards_;
  scene::Camera cache_camera_{};
  std::vector<std::uint8_t> cache_gray_;
  std::vector<std::uint16_t> cache_ids_;
  std::vector<float> cache_depth_;
};

// Gray level of pixels that no primitive covers (id kIdNone).
inline constexpr std::uint8_t kSkyGray = 40;

// Camera intrinsics as the renderer uses them (pixel centres at integer + 0.5):
// u = cx + f * x / z, v = cy + f * y / z with f = (height / 2) / tan(fov_y / 2).
struct Intrinsics {
  double f, cx, cy;
};
Intrinsics intrinsics(const scene::Camera& camera, int width, int height);

// Visible share of each board k (id kIdBoardFirst + k) in `frame`: pixels carrying the
// board's id divided by the pixels carrying it in `background` (0 where the background has
// none). Both frames must have the same size.
std::array<float, scene::kNumBoards> marker_visible_fraction(const Frame& frame,
                                                             const Frame& background);

// Per-pixel source class of the id buffer (scene::Source: 0 static, 1 arm, 2 ball),
// downsampled to w x h: each output cell takes the class with the largest covered area of
// its footprint (the same exact fractional footprint as area_downsample); ties go to the
// higher class (ball over arm over static).
void source_downsample(const Frame& in, int w, int h, std::vector<std::uint8_t>& out);

// The tag36h11 bit image of `tag_id` including its white border ring, row-major
// total_width x total_width (10 x 10), 0 = black, 255 = white (from libapriltag).
std::vector<std::uint8_t> tag36h11_image(int tag_id);
inline constexpr int kTagCells = 10;

// Area (box-filter) downsample of the gray image to w x h (any size not larger than the
// input; fractional pixel coverage is weighted exactly, so 320x240 -> 32x32 works). Used
// for the 32x32 network image, which keeps the detection image's field of view.
void area_downsample(const Frame& in, int w, int h, std::vector<std::uint8_t>& out);

}  // namespace efference::render
