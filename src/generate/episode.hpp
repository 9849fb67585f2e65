#pragma once
// One episode: its own World (seeded from the job seed and the episode index), frames
// 0..count rendered at the sample period, and sample i built from frames i and i+1. Every
// thread owns one EpisodeGenerator (renderer and frame buffers); nothing is shared, so an
// episode's bytes do not depend on the thread that ran it.
#include <array>
#include <cstdint>
#include <vector>

#include "data/dataset.hpp"
#include "flow/variational_flow.hpp"
#include "generate/scenario.hpp"
#include "render/renderer.hpp"
#include "render/true_motion.hpp"

namespace efference::generate {

// Wall seconds spent per stage (summed over threads when merged).
struct StageTimes {
  double sim_s = 0, render_s = 0, flow_s = 0, label_s = 0, write_s = 0;
  std::int64_t samples = 0;
  void add(const StageTimes& o);
};

// The scene without arm and balls, at both resolutions, with each board's unoccluded pixel
// count (the denominator of marker_visible).
struct BackgroundRender {
  data::Background images;
  std::array<std::int64_t, data::kMarkers> board_pixels{};
};
BackgroundRender render_background(const Scenario& job);

// Ground truth for the pair (a, b) of id buffers at the detection resolution:
// source (32,32): per cell, the class of the moving objects whose pixels overlap the cell in
// frame a or b, ball (2) over arm (1) over static (0); an object "moves" if some pixel holds
// it in one frame and not in the other.
void source_mask(const std::vector<std::uint16_t>& ids_a, const std::vector<std::uint16_t>& ids_b,
                 int w, int h, std::vector<std::uint8_t>& moved_scratch, std::uint8_t* out32);
// visible (9): pixels of board k in `ids` / board_pixels[k] (0 if the board is out of view).
void marker_visibility(const std::vector<std::uint16_t>& ids,
                       const std::array<std::int64_t, data::kMarkers>& board_pixels, float* out);

class EpisodeGenerator {
 public:
  EpisodeGenerator(const Scenario& job, const BackgroundRender& background);
  // Fills `out` with the episode's samples (resized; buffers reused).
  void run(const Episode& ep, data::Samples& out, StageTimes& times);

 private:
  const Scenario& job_;
  const BackgroundRender& background_;
  render::Renderer renderer_;
  scene::Camera camera_;
  render::Frame frame_[2];
  scene::Scene scene_[2];  // kept only for the true motion
  std::vector<std::uint8_t> small_[2];
  std::vector<std::uint8_t> moved_;
  render::MotionField motion_, motion_small_;
  flow::VariationalFlow variational_;  // one per thread: it keeps each level's analysis
  std::vector<float> flow_u_, flow_v_;
};

// The training target of the pair (prev, next) of 32x32 frames by the job's method:
// |flow| / flow_scale into mag (32x32), and with dir atan2(v, u) (flow::direction) into it,
// 0 where mag is 0.
// Farneback's magnitude is vision::farneback_magnitude's, bit for bit.
void flow_target(const Scenario& job, flow::VariationalFlow& variational, const std::uint8_t* prev,
                 const std::uint8_t* next, std::vector<float>& u, std::vector<float>& v, float* mag,
                 float* dir);

}  // namespace efference::generate
