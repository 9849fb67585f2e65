#pragma once
// A dense motion field and the two per-pixel quantities the training target can take from
// it: magnitude (the paper's target) and direction (the paper's suggested extra channel).
#include <vector>

namespace efference::flow {

// (u, v) per pixel, in pixels of the image the flow was estimated on: the surface point at
// pixel (x, y) of the first frame is at (x + u, y + v) in the second. x grows to the right,
// y downwards (row 0 is the top).
struct FlowField {
  int width = 0, height = 0;
  std::vector<float> u, v;  // row-major
};

// sqrt(u^2 + v^2) / scale per pixel.
std::vector<float> magnitude(const FlowField& f, float scale = 1.0f);

// atan2(v, u) per pixel in radians, in [-pi, pi]; 0 where the flow is exactly zero. With y
// downwards, a positive angle turns clockwise on the screen (pi/2 is straight down).
std::vector<float> direction(const FlowField& f);

}  // namespace efference::flow
