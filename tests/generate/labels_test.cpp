// source_mask and marker_visibility on hand-made id buffers.
#include <gtest/gtest.h>

#include "generate/episode.hpp"
#include "scene/scene.hpp"

namespace efference::generate {
namespace {

constexpr int kW = 64, kH = 48;  // cells of 2 x 1.5 pixels

std::vector<std::uint16_t> ids_with(
    std::initializer_list<std::tuple<int, int, int, int, std::uint16_t>> rects) {
  std::vector<std::uint16_t> ids(kW * kH, scene::kIdTable);
  for (auto [x0, y0, x1, y1, id] : rects)
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) ids[y * kW + x] = id;
  return ids;
}

TEST(SourceMask, StaticSceneIsAllStatic) {
  const auto a = ids_with({{10, 10, 20, 20, scene::kIdArmFirst}, {30, 5, 40, 9, 1000}});
  std::vector<std::uint8_t> scratch, out(32 * 32, 9);
  source_mask(a, a, kW, kH, scratch, out.data());
  for (std::uint8_t v : out) ASSERT_EQ(v, 0) << "nothing moved, yet a cell is marked";
}

TEST(SourceMask, MovingArmMarksCellsOfBothFramesOnly) {
  // Arm link 3 moves right by 4 px; link 0 and a resting ball stay put.
  const std::uint16_t link3 = scene::kIdArmFirst + 3, link0 = scene::kIdArmFirst;
  const auto a = ids_with({{10, 12, 18, 18, link3}, {40, 30, 50, 40, link0}, {2, 2, 6, 6, 1005}});
  const auto b = ids_with({{14, 12, 22, 18, link3}, {40, 30, 50, 40, link0}, {2, 2, 6, 6, 1005}});
  std::vector<std::uint8_t> scratch, out(32 * 32);
  source_mask(a, b, kW, kH, scratch, out.data());
  for (int cy = 0; cy < 32; ++cy)
    for (int cx = 0; cx < 32; ++cx) {
      // Cell (cx, cy) covers x in [2cx, 2cx+2), y in [1.5cy, 1.5cy+1.5).
      const bool x_in = 2 * cx + 2 > 10 && 2 * cx < 22;
      const bool y_in = (cy + 1) * 48 > 12 * 32 && cy * 48 < 18 * 32;
      ASSERT_EQ(out[cy * 32 + cx], (x_in && y_in) ? 1 : 0) << cx << "," << cy;
    }
}

TEST(SourceMask, BallWinsOverArmInASharedCell) {
  const std::uint16_t arm = scene::kIdArmFirst + 1;
  const auto a = ids_with({{0, 0, 6, 6, arm}, {6, 0, 8, 3, 1001}});
  const auto b = ids_with({{0, 0, 7, 6, arm}, {6, 2, 8, 5, 1001}});
  std::vector<std::uint8_t> scratch, out(32 * 32);
  source_mask(a, b, kW, kH, scratch, out.data());
  EXPECT_EQ(out[0 * 32 + 3], 2);  // x 6..8, y 0..1.5: ball in both frames, arm in b
  EXPECT_EQ(out[0 * 32 + 0], 1);  // arm only
  EXPECT_EQ(out[10 * 32 + 20], 0);
}

TEST(MarkerVisibility, FractionOfTheUnoccludedBoard) {
  std::vector<std::uint16_t> ids(100, scene::kIdTable);
  for (int i = 0; i < 40; ++i) ids[i] = scene::kIdBoardFirst + 2;
  for (int i = 40; i < 50; ++i) ids[i] = scene::kIdBoardFirst + 8;
  std::array<std::int64_t, data::kMarkers> full{};
  full[2] = 80;
  full[8] = 10;
  full[5] = 30;  // fully occluded
  float v[data::kMarkers];
  marker_visibility(ids, full, v);
  EXPECT_FLOAT_EQ(v[2], 0.5f);
  EXPECT_FLOAT_EQ(v[8], 1.0f);
  EXPECT_FLOAT_EQ(v[5], 0.0f);
  EXPECT_FLOAT_EQ(v[0], 0.0f);  // out of view in the background
}

}  // namespace
}  // namespace efference::generate
