// Renderer: projected areas and id buffers against pinhole geometry, the span rasterizer
// against a brute-force pixel test, the static-part cache against a full render, and the
// box-filter downsample against a floating-point reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/rng.hpp"
#include "render/raster.hpp"
#include "render/renderer.hpp"
#include "sim/world.hpp"

using namespace efference;
using Eigen::Vector3d;

namespace {

constexpr int W = 320, H = 240;

scene::Camera identity_camera(double fov_y = 60.0) {
  scene::Camera c;  // camera frame == world frame: looking along +z, y down
  c.fov_y_deg = fov_y;
  c.light_dir = Vector3d(0, 0, -1);  // toward the camera: faces pointing at it are lit fully
  c.ambient = 0.2;
  return c;
}

int count_id(const render::Frame& f, std::uint16_t id) {
  int n = 0;
  for (auto v : f.ids) n += v == id;
  return n;
}

}  // namespace

TEST(Renderer, BoxProjectsToExpectedSquare) {
  const auto cam = identity_camera();
  scene::Scene s;
  scene::Box b{{}, Vector3d(0.2, 0.2, 0.2), 0.8f, 7};
  b.pose.p = Vector3d(0, 0, 2.0);
  s.boxes.push_back(b);
  render::Renderer r(W, H);
  render::Frame f;
  r.render(s, cam, f);
  const auto in = render::intrinsics(cam, W, H);
  const double side = in.f * 0.4 / 1.8;  // front face at z = 1.8
  const int n = count_id(f, 7);
  EXPECT_NEAR(n, side * side, 2 * side + 1) << "side " << side;
  // Id buffer: inside the projected square (1 px margin) the box, outside it nothing.
  const double x0 = in.cx - side / 2, x1 = in.cx + side / 2;
  const double y0 = in.cy - side / 2, y1 = in.cy + side / 2;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      const auto id = f.ids[y * W + x];
      if (px > x0 + 1 && px < x1 - 1 && py > y0 + 1 && py < y1 - 1) {
        ASSERT_EQ(id, 7) << x << "," << y;
        // Lit head-on: gray = albedo * (ambient + (1 - ambient) * 1).
        ASSERT_EQ(f.gray[y * W + x], static_cast<std::uint8_t>(0.8 * 255 + 0.5));
      }
      if (px < x0 - 1 || px > x1 + 1 || py < y0 - 1 || py > y1 + 1) {
        ASSERT_EQ(id, scene::kIdNone) << x << "," << y;
        ASSERT_EQ(f.gray[y * W + x], render::kSkyGray);
      }
    }
}

TEST(Renderer, NearerPrimitiveWinsDepthTest) {
  const auto cam = identity_camera();
  scene::Scene s;
  scene::Box far{{}, Vector3d(0.5, 0.5, 0.1), 0.3f, 5};
  far.pose.p = Vector3d(0, 0, 3.0);
  s.boxes.push_back(far);
  s.spheres.push_back(scene::Sphere{Vector3d(0, 0, 1.5), 0.1, 0.9f, 1000});
  render::Renderer r(W, H);
  render::Frame f;
  r.render(s, cam, f);
  const auto in = render::intrinsics(cam, W, H);
  EXPECT_EQ(f.ids[static_cast<int>(in.cy) * W + static_cast<int>(in.cx)], 1000);
  // Silhouette of a sphere: a circle of radius f r / sqrt(d^2 - r^2); the 16-sided
  // tessellation covers between cos(pi/16)^2 (inscribed) and all of it.
  const double rad = in.f * 0.1 / std::sqrt(1.5 * 1.5 - 0.01);
  const double disc = M_PI * rad * rad;
  const int n = count_id(f, 1000);
  EXPECT_LT(n, disc + 2 * M_PI * rad);
  EXPECT_GT(n, disc * std::pow(std::cos(M_PI / 16), 2) - 2 * M_PI * rad);
}

TEST(Renderer, PrimitivesBehindTheCameraAreClipped) {
  const auto cam = identity_camera();
  scene::Scene s;
  scene::Box b{{}, Vector3d(0.5, 0.5, 0.5), 0.5f, 4};  // entirely behind
  b.pose.p = Vector3d(0, 0, -2.0);
  s.boxes.push_back(b);
  // Reaches far enough that its horizon is within a pixel of the image centre row.
  scene::Box floor{{}, Vector3d(1e4, 0.01, 1e4), 0.5f, 2};  // straddles the camera plane
  floor.pose.p = Vector3d(0, 0.5, 0);
  s.boxes.push_back(floor);
  render::Renderer r(W, H);
  render::Frame f;
  r.render(s, cam, f);
  EXPECT_EQ(count_id(f, 4), 0);
  // The plane y = 0.49 (below the camera) fills exactly the lower half of the image.
  for (int y = 0; y < H; ++y) {
    const bool lower = y >= H / 2;
    for (int x = 0; x < W; x += 7) ASSERT_EQ(f.ids[y * W + x] == 2, lower) << x << "," << y;
  }
}

TEST(Raster, SpanScanMatchesBruteForceCoverage) {
  Rng rng(2024, "raster-test");
  std::printf("seed 2024\n");
  constexpr int w = 97, h = 61;
  std::vector<float> depth(w * h);
  std::vector<std::uint8_t> gray(w * h);
  std::vector<std::uint16_t> ids(w * h);
  const render::detail::Target t{w,           h,         50.0, w / 2.0, h / 2.0, depth.data(),
                                 gray.data(), ids.data()};
  for (int trial = 0; trial < 300; ++trial) {
    std::fill(depth.begin(), depth.end(), 0.f);
    std::fill(ids.begin(), ids.end(), 0);
    render::detail::CamVertex v[3];
    double sx[3], sy[3], iz[3], a[3][3] = {};
    for (int k = 0; k < 3; ++k) {
      const double z = rng.uniform(0.5, 3.0);
      // Some triangles snapped to a coarse grid, so vertices and edges hit pixel centres.
      double x = rng.uniform(-1.5, 1.5) * z, y = rng.uniform(-1.0, 1.0) * z;
      if (trial % 3 == 0) {
        x = (std::round((t.cx + t.f * x / z) - 0.5) + 0.5 - t.cx) * z / t.f;
        y = (std::round((t.cy + t.f * y / z) - 0.5) + 0.5 - t.cy) * z / t.f;
      }
      v[k] = render::detail::CamVertex{x, y, z, {0.5, 0, 0}};
      iz[k] = 1.0 / z;
      sx[k] = t.cx + t.f * x * iz[k];
      sy[k] = t.cy + t.f * y * iz[k];
    }
    render::detail::draw_shaded(t, v, 9);
    const render::detail::Triangle tri(sx, sy, iz, a);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool want = !tri.empty() && tri.covers(x + 0.5, y + 0.5);
        ASSERT_EQ(ids[y * w + x] == 9, want) << "trial " << trial << " pixel " << x << "," << y;
      }
  }
}

TEST(Raster, SharedEdgeCoversEachPixelOnce) {
  // Two triangles of a quad whose diagonal passes exactly through pixel centres.
  const double sx0[3] = {10.5, 40.5, 40.5}, sy0[3] = {10.5, 10.5, 40.5};
  const double sx1[3] = {10.5, 40.5, 10.5}, sy1[3] = {10.5, 40.5, 40.5};
  const double iz[3] = {1, 1, 1}, a[3][3] = {};
  const render::detail::Triangle t0(sx0, sy0, iz, a), t1(sx1, sy1, iz, a);
  for (int y = 12; y < 39; ++y)
    for (int x = 12; x < 39; ++x)
      ASSERT_EQ(t0.covers(x + 0.5, y + 0.5) + t1.covers(x + 0.5, y + 0.5), 1) << x << "," << y;
}

TEST(Renderer, CachedStaticPartGivesSameBytesAsFullRender) {
  sim::WorldConfig cfg;
  cfg.scenario = sim::Scenario::DS3;
  cfg.ball_period_s = 0.5;
  cfg.max_balls = 10;
  sim::World world(cfg, 5);
  const auto cam = sim::World::camera(cfg);
  render::Renderer cached(W, H);
  render::Frame a, b, bg;
  cached.render(sim::World::background_scene(cfg), cam, bg);
  for (int i = 1; i <= 5; ++i) {
    world.advance_to(0.6 * i);
    cached.render(world.scene(), cam, a);
    render::Renderer fresh(W, H);
    fresh.render(world.scene(), cam, b);
    ASSERT_EQ(a.gray, b.gray) << "frame " << i;
    ASSERT_EQ(a.ids, b.ids) << "frame " << i;
  }
  // A changed static part (another camera) must not come from the cache.
  auto cam2 = cam;
  cam2.pose.p.z() += 0.05;
  cached.render(world.scene(), cam2, a);
  render::Renderer fresh(W, H);
  fresh.render(world.scene(), cam2, b);
  EXPECT_EQ(a.gray, b.gray);
}

// Reference: overlap areas in floating point, per output pixel.
static std::vector<double> reference_downsample(const render::Frame& in, int w, int h) {
  std::vector<double> out(w * h);
  const double sx = double(in.width) / w, sy = double(in.height) / h;
  for (int oy = 0; oy < h; ++oy)
    for (int ox = 0; ox < w; ++ox) {
      double sum = 0;
      for (int y = 0; y < in.height; ++y) {
        const double oyl = std::max(double(y), oy * sy), oyh = std::min(y + 1.0, (oy + 1) * sy);
        if (oyh <= oyl) continue;
        for (int x = 0; x < in.width; ++x) {
          const double oxl = std::max(double(x), ox * sx), oxh = std::min(x + 1.0, (ox + 1) * sx);
          if (oxh <= oxl) continue;
          sum += (oxh - oxl) * (oyh - oyl) * in.gray[y * in.width + x];
        }
      }
      out[oy * w + ox] = sum / (sx * sy);
    }
  return out;
}

TEST(AreaDownsample, MatchesReferenceAndPreservesMean) {
  Rng rng(77, "downsample-test");
  for (auto [iw, ih, ow, oh] : {std::array<int, 4>{320, 240, 32, 32},
                                {160, 120, 32, 32},
                                {37, 23, 5, 7},
                                {64, 64, 64, 64}}) {
    render::Frame in;
    in.width = iw;
    in.height = ih;
    in.gray.resize(iw * ih);
    for (auto& g : in.gray) g = static_cast<std::uint8_t>(rng.below(256));
    std::vector<std::uint8_t> out;
    render::area_downsample(in, ow, oh, out);
    const auto ref = reference_downsample(in, ow, oh);
    double mean_in = 0, mean_out = 0;
    for (auto g : in.gray) mean_in += g;
    mean_in /= in.gray.size();
    for (int i = 0; i < ow * oh; ++i) {
      ASSERT_LE(std::abs(out[i] - ref[i]), 0.5 + 1e-9) << iw << "x" << ih << " px " << i;
      mean_out += out[i];
    }
    mean_out /= out.size();
    EXPECT_NEAR(mean_out, mean_in, 0.5) << iw << "x" << ih << " -> " << ow << "x" << oh;
  }
  render::Frame in;
  in.width = 10;
  in.height = 10;
  in.gray.assign(100, 0);
  std::vector<std::uint8_t> out;
  EXPECT_THROW(render::area_downsample(in, 11, 5, out), std::invalid_argument);
}

TEST(SourceDownsample, LargestAreaWinsTiesGoToMovingClass) {
  render::Frame in;
  in.width = 4;
  in.height = 2;
  // Cell 0 (x 0-1): 3 static, 1 arm -> static. Cell 1 (x 2-3): 2 arm, 2 ball -> ball.
  in.ids = {1, 1, 100, 1000, 1, 100, 100, 1000};
  std::vector<std::uint8_t> out;
  render::source_downsample(in, 2, 1, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], 0);
  EXPECT_EQ(out[1], 2);
}

TEST(MarkerVisibleFraction, CountsBoardPixelsAgainstBackground) {
  render::Frame bg, f;
  bg.width = f.width = 4;
  bg.height = f.height = 1;
  bg.ids = {10, 10, 11, 11};
  f.ids = {10, 100, 100, 100};
  const auto v = render::marker_visible_fraction(f, bg);
  EXPECT_FLOAT_EQ(v[0], 0.5f);
  EXPECT_FLOAT_EQ(v[1], 0.0f);
  EXPECT_FLOAT_EQ(v[2], 0.0f);  // not in the background at all
}

TEST(TagTexture, HasWhiteRingBlackBorderAndDistinctCodes) {
  const auto t0 = render::tag36h11_image(0), t1 = render::tag36h11_image(1);
  ASSERT_EQ(t0.size(), 100u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(t0[i], 255);
    EXPECT_EQ(t0[90 + i], 255);
    EXPECT_EQ(t0[10 * i], 255);
    EXPECT_EQ(t0[10 * i + 9], 255);
  }
  for (int i = 1; i < 9; ++i) {
    EXPECT_EQ(t0[10 + i], 0);
    EXPECT_EQ(t0[80 + i], 0);
  }
  EXPECT_NE(t0, t1);
  EXPECT_THROW(render::tag36h11_image(100000), std::invalid_argument);
}
