#pragma once
// True motion between two rendered frames, from the renderer's id and depth buffers and
// the objects' poses in both scenes: for every pixel of frame a, where the surface point it
// shows is in frame b. The optical-flow estimators are measured against it.
#include <cstdint>
#include <vector>

#include "render/renderer.hpp"
#include "scene/scene.hpp"

namespace efference::render {

struct MotionField {
  int width = 0, height = 0;
  std::vector<float> u, v;          // pixels of this field's resolution, x right, y down
  std::vector<std::uint8_t> valid;  // 1 where the motion is observable in both frames
  // w x h of zero motion, nothing valid.
  void reset(int w, int h) {
    width = w;
    height = h;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    u.assign(n, 0.0f);
    v.assign(n, 0.0f);
    valid.assign(n, 0);
  }
};

// Frames a and b rendered from scene_a and scene_b with the same camera and size. Every
// object is rigid: an id's motion is the change of its primitive's pose (a sphere's
// centre only: balls are untextured, so their spin is invisible). Pixels of static ids and
// of the sky move by exactly 0.
//
// A pixel is invalid (valid 0, motion 0) when its point is not visible in frame b
// (occluded, or moved out of view) or when frame b shows there a point that frame a did
// not (disoccluded: the background an object uncovered); visible means the pixel the point
// projects to in the other frame shows the same id within 1.5% of the point's depth.
void true_motion(const Frame& a, const Frame& b, const scene::Scene& scene_a,
                 const scene::Scene& scene_b, const scene::Camera& camera, MotionField& out);

// Box-filter reduction to w x h with the footprints of area_downsample: each cell is the
// area-weighted mean motion of the valid pixels it overlaps, rescaled to cell units. A cell
// is valid if those cover at least half of it; an invalid cell holds 0. (Requiring all of
// them would leave almost no cell on a moving arm valid: the arm is about as thin as a
// cell, and its edges are occluded or disoccluded by definition.)
void motion_downsample(const MotionField& in, int w, int h, MotionField& out);

}  // namespace efference::render
