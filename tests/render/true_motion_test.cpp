// True motion from id and depth buffers: zero on static scenes, the closed-form image
// rotation for a link turning about an axis parallel to the optical axis, occlusion and
// disocclusion marked invalid, and the 32x32 reduction.
#include <gtest/gtest.h>

#include <cmath>

#include "render/renderer.hpp"
#include "render/true_motion.hpp"
#include "sim/world.hpp"

using namespace efference;
using Eigen::Vector3d;

namespace {

constexpr int W = 320, H = 240;

scene::Camera identity_camera() {
  scene::Camera c;  // camera frame == world frame: looking along +z, y down
  c.fov_y_deg = 60.0;
  return c;
}

Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).matrix(); }

TEST(TrueMotion, ZeroAndValidEverywhereOnAStaticScene) {
  sim::WorldConfig cfg;
  const scene::Scene bg = sim::World::background_scene(cfg);
  const scene::Camera cam = sim::World::camera(cfg);
  // The full scene twice at one instant: the arm is there but has not moved.
  sim::World world(cfg, 7);
  world.advance_to(0.5);
  const scene::Scene full = world.scene();
  for (const scene::Scene* s : {&bg, &full}) {
    render::Renderer r(W, H);
    render::Frame a, b;
    r.render(*s, cam, a);
    r.render(*s, cam, b);
    render::MotionField m;
    render::true_motion(a, b, *s, *s, cam, m);
    for (std::size_t p = 0; p < m.u.size(); ++p) {
      ASSERT_EQ(m.u[p], 0.0f) << p;
      ASSERT_EQ(m.v[p], 0.0f) << p;
      ASSERT_EQ(m.valid[p], 1) << p;
    }
  }
}

// An arm link (a thin box facing the camera) turns by 5 degrees about a joint axis parallel
// to the optical axis, in front of a static wall: its front face stays at one depth, so in
// the image it turns by the same angle about the joint's projection at that depth.
TEST(TrueMotion, MatchesASingleJointRotation) {
  const scene::Camera cam = identity_camera();
  const double face_z = 1.5 - 0.01, angle = 5.0 * M_PI / 180.0;
  // The camera looks between the link's side faces in both frames, so only its front face shows.
  const Vector3d joint(-0.25, 0.0, 1.5);
  scene::Box link{{}, Vector3d(0.3, 0.08, 0.01), 0.7f, scene::kIdArmFirst + 3};
  link.pose.p = joint + Vector3d(0.3, 0.0, 0.0);
  scene::Box wall{{}, Vector3d(3.0, 3.0, 0.05), 0.4f, scene::kIdTable};
  wall.pose.p = Vector3d(0, 0, 2.5);
  scene::Scene sa, sb;
  sa.boxes = {wall, link};
  link.pose.R = rot_z(angle);
  link.pose.p = joint + rot_z(angle) * (sa.boxes[1].pose.p - joint);
  sb.boxes = {wall, link};

  render::Renderer r(W, H);
  render::Frame a, b;
  r.render(sa, cam, a);
  r.render(sb, cam, b);
  render::MotionField m;
  render::true_motion(a, b, sa, sb, cam, m);

  const render::Intrinsics in = render::intrinsics(cam, W, H);
  const double jx = in.cx + in.f * joint.x() / face_z, jy = in.cy + in.f * joint.y() / face_z;
  const double c = std::cos(angle), s = std::sin(angle);
  int link_px = 0, link_valid = 0;
  double worst = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * W + x;
      if (a.ids[p] != b.ids[p]) {
        ASSERT_EQ(m.valid[p], 0) << "occluded or disoccluded at " << x << "," << y;
        continue;
      }
      if (a.ids[p] == scene::kIdTable) {
        ASSERT_EQ(m.valid[p], 1) << x << "," << y;
        ASSERT_EQ(m.u[p], 0.0f);
        ASSERT_EQ(m.v[p], 0.0f);
        continue;
      }
      ASSERT_EQ(a.ids[p], link.id);
      ++link_px;
      if (!m.valid[p]) continue;
      ++link_valid;
      const double dx = x + 0.5 - jx, dy = y + 0.5 - jy;
      const double eu = jx + c * dx - s * dy - (x + 0.5), ev = jy + s * dx + c * dy - (y + 0.5);
      worst = std::max(worst, std::hypot(m.u[p] - eu, m.v[p] - ev));
    }
  EXPECT_GT(link_px, 1000);
  // Only pixels at the face's rim may fail the visibility test.
  EXPECT_GT(link_valid, 0.9 * link_px);
  EXPECT_LT(worst, 1e-3) << "pixels";
}

// One 32x32 cell is 10 x 7.5 detection pixels: cell (cx, cy) covers columns 10 cx ..
// 10 cx + 9 and rows [7.5 cy, 7.5 cy + 7.5), the end rows by the fraction they overlap.
TEST(TrueMotion, DownsampledToCellsWithTheDetectionFootprints) {
  render::MotionField m;
  m.width = W;
  m.height = H;
  m.u.assign(W * H, 10.0f);
  m.v.assign(W * H, -7.5f);
  m.valid.assign(W * H, 1);
  // Cell (5, 13), rows 97.5..105: 7 of its 7.5 rows invalid -> the cell is invalid.
  for (int y = 98; y < 105; ++y)
    for (int x = 50; x < 60; ++x) m.valid[y * W + x] = 0;
  // Cell (20, 4), rows 30..37.5 (row 37 at half weight, shared with cell (20, 5)): in rows
  // 30..36 columns 200..204 move by 20, 205..209 by 10, and column 200 is unobservable. The
  // cell is the mean over its valid area.
  for (int y = 30; y < 37; ++y) {
    for (int x = 200; x < 205; ++x) m.u[y * W + x] = 20.0f;
    m.valid[y * W + 200] = 0;
  }
  render::MotionField s;
  render::motion_downsample(m, 32, 32, s);
  for (int cy = 0; cy < 32; ++cy)
    for (int cx = 0; cx < 32; ++cx) {
      const std::size_t c = static_cast<std::size_t>(cy) * 32 + cx;
      if (cx == 5 && cy == 13) {
        EXPECT_EQ(s.valid[c], 0);
        EXPECT_EQ(s.u[c], 0.0f);
        EXPECT_EQ(s.v[c], 0.0f);
        continue;
      }
      ASSERT_EQ(s.valid[c], 1) << cx << "," << cy;
      ASSERT_FLOAT_EQ(s.v[c], -1.0f) << cx << "," << cy;
      if (cx == 20 && cy == 4) {
        EXPECT_FLOAT_EQ(
            s.u[c], (7 * (4 * 20.0f + 5 * 10.0f) + 0.5f * 10 * 10.0f) / (7 * 9 + 0.5f * 10) / 10);
        continue;
      }
      ASSERT_FLOAT_EQ(s.u[c], 1.0f) << cx << "," << cy;
    }
}

}  // namespace
