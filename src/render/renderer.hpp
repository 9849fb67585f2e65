#pragma once
// CONTRACT (written before the implementation; the render module implements it and may add
// to it, but other modules code against exactly this).
//
// A small deterministic CPU rasterizer: no GPU, no global state, the same bytes on every
// thread. Draws scene primitives with Lambert shading and AprilTag tag36h11 textures on
// the boards, and an object-id buffer for ground truth.
#include <cstdint>
#include <vector>

#include "scene/scene.hpp"

namespace efference::render {

struct Frame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> gray;  // row-major, height x width
  std::vector<std::uint16_t> ids;  // object id per pixel (scene::kId*)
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
};

// Area (box-filter) downsample of the gray image to w x h (any size not larger than the
// input; fractional pixel coverage is weighted exactly, so 320x240 -> 32x32 works). Used
// for the 32x32 network image, which keeps the detection image's field of view.
void area_downsample(const Frame& in, int w, int h, std::vector<std::uint8_t>& out);

}  // namespace efference::render
