// The marker census: every board found on frames that equal the background, none found
// twice, and a board shown away from its place in the background counted as a false
// detection, for any thread count.
#include <gtest/gtest.h>

#include <cstring>

#include "attenuate/census.hpp"
#include "render/renderer.hpp"
#include "sim/world.hpp"

namespace efference::attenuate {
namespace {

render::Frame render_scene(const scene::Scene& s, const sim::WorldConfig& cfg) {
  render::Renderer r(cfg.image_width, cfg.image_height);
  render::Frame f;
  r.render(s, sim::World::camera(cfg), f);
  return f;
}

TEST(MarkerCensus, BackgroundFramesAndAMovedBoard) {
  const sim::WorldConfig cfg;
  const scene::Scene bg_scene = sim::World::background_scene(cfg);
  const render::Frame bg = render_scene(bg_scene, cfg);
  // Board 4 shifted 0.1 m sideways: still decodable, but not where the background has it.
  scene::Scene moved = bg_scene;
  moved.boards[4].pose.p += 0.1 * moved.boards[4].pose.R.col(0);
  const render::Frame shifted = render_scene(moved, cfg);

  DetectionImages im;
  im.width = bg.width;
  im.height = bg.height;
  im.count = 3;
  im.background = bg.gray;
  for (const auto* f : {&bg, &shifted, &bg})
    im.frames.insert(im.frames.end(), f->gray.begin(), f->gray.end());
  for (int threads : {1, 2}) {
    const MarkerCensus c = marker_census(im, threads);
    EXPECT_EQ(c.frames, 3);
    EXPECT_EQ(c.background_found, 9);
    EXPECT_NEAR(c.mean_found, (9 + 8 + 9) / 3.0, 1e-12);
    EXPECT_EQ(c.false_detections, 1);
    EXPECT_EQ(c.histogram[9], 2);
    EXPECT_EQ(c.histogram[8], 1);
    EXPECT_NEAR(c.board_rate[4], 2 / 3.0, 1e-12);
    EXPECT_EQ(c.board_rate[0], 1.0);
  }
}

}  // namespace
}  // namespace efference::attenuate
