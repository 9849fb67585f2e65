// AprilTag detection on rendered frames: every marker in the background, none where the
// arm hides most of a board, nothing on an empty image, the same answers from detectors
// running concurrently on OpenMP threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>

#include "core/error.hpp"
#include "markers/detector.hpp"
#include "render/renderer.hpp"
#include "sim/layout.hpp"
#include "sim/world.hpp"

using namespace efference;

namespace {

render::Frame background(const sim::WorldConfig& cfg) {
  render::Renderer r(cfg.image_width, cfg.image_height);
  render::Frame f;
  r.render(sim::World::background_scene(cfg), sim::World::camera(cfg), f);
  return f;
}

}  // namespace

TEST(MarkerDetector, FindsAllNineInTheBackground) {
  sim::WorldConfig cfg;
  const auto bg = background(cfg);
  markers::MarkerDetector det;
  const auto ids = det.detect_ids(bg.gray.data(), bg.width, bg.height, bg.width);
  EXPECT_EQ(ids, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8}));
  // Each detection sits on its own board in the id buffer.
  for (const auto& d : det.detect(bg.gray.data(), bg.width, bg.height, bg.width)) {
    const int x = static_cast<int>(d.center[0]), y = static_cast<int>(d.center[1]);
    EXPECT_EQ(scene::board_of(bg.ids[y * bg.width + x]), d.id);
  }
}

TEST(MarkerDetector, DetectionImageHasThreePixelsPerTagCell) {
  // At the default 320x240 the farthest board has about 4 px per tag cell; at 160x120 it
  // would have 2, where quads start to be missed: detect on 320x240 or larger.
  sim::WorldConfig cfg;
  const auto bg = background(cfg);
  for (int k = 0; k < scene::kNumBoards; ++k) {
    int x0 = bg.width, x1 = -1, y0 = bg.height, y1 = -1;
    for (int y = 0; y < bg.height; ++y)
      for (int x = 0; x < bg.width; ++x)
        if (scene::board_of(bg.ids[y * bg.width + x]) == k)
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    // The tag spans kTagFraction of the board and 10 cells.
    const double f = sim::layout::kTagFraction;
    const double cells_x = f * (x1 - x0 + 1) / 10, cells_y = f * (y1 - y0 + 1) / 10;
    EXPECT_GE(std::min(cells_x, cells_y), 3.0) << "board " << k;
  }
}

TEST(MarkerDetector, EmptyImageHasNoDetections) {
  std::vector<std::uint8_t> img(320 * 240, 128);
  markers::MarkerDetector det;
  EXPECT_EQ(det.count(img.data(), 320, 240, 320), 0);
  EXPECT_THROW(det.count(img.data(), 320, 240, 100), InputError);
}

TEST(MarkerDetector, OccludedBoardsAreNotDetected) {
  sim::WorldConfig cfg;
  const auto bg = background(cfg);
  sim::World world(cfg, 11);
  render::Renderer r(cfg.image_width, cfg.image_height);
  const auto cam = sim::World::camera(cfg);
  markers::MarkerDetector det;
  render::Frame f;
  int hidden = 0, hidden_detected = 0, clear = 0, clear_detected = 0;
  for (int i = 1; i <= 400; ++i) {
    world.advance_to(0.2 * i);
    r.render(world.scene(), cam, f);
    const auto vis = render::marker_visible_fraction(f, bg);
    const auto ids = det.detect_ids(f.gray.data(), f.width, f.height, f.width);
    for (int k = 0; k < scene::kNumBoards; ++k) {
      const bool found = std::find(ids.begin(), ids.end(), k) != ids.end();
      // Measured over 1500 babbling frames: no board below 0.8 visible was detected.
      if (vis[k] < 0.7f) hidden++, hidden_detected += found;
      if (vis[k] == 1.0f) clear++, clear_detected += found;
    }
  }
  std::printf("hidden %d (detected %d), clear %d (detected %d)\n", hidden, hidden_detected, clear,
              clear_detected);
  ASSERT_GE(hidden, 10) << "babbling should hide boards behind the arm in some frames";
  EXPECT_EQ(hidden_detected, 0);
  EXPECT_GE(clear_detected, 0.98 * clear);
}

TEST(MarkerDetector, ConcurrentDetectorsAgreeWithSequential) {
  sim::WorldConfig cfg;
  sim::World world(cfg, 3);
  render::Renderer r(cfg.image_width, cfg.image_height);
  std::vector<render::Frame> frames(8);
  for (int i = 0; i < 8; ++i) {
    world.advance_to(1.0 + i);
    r.render(world.scene(), sim::World::camera(cfg), frames[i]);
  }
  std::vector<std::vector<int>> seq(8), par(8);
  markers::MarkerDetector det;
  for (int i = 0; i < 8; ++i)
    seq[i] =
        det.detect_ids(frames[i].gray.data(), frames[i].width, frames[i].height, frames[i].width);
#pragma omp parallel num_threads(2)
  {
    markers::MarkerDetector mine;  // one per thread
#pragma omp for schedule(static)
    for (int i = 0; i < 8; ++i)
      par[i] = mine.detect_ids(frames[i].gray.data(), frames[i].width, frames[i].height,
                               frames[i].width);
  }
  EXPECT_EQ(seq, par);
}
