#include "sim/layout.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace efference::sim::layout {
namespace {

using Eigen::Vector3d;
constexpr double kDeg = M_PI / 180.0;

// Tilt of every board from facing the eye toward standing upright (deg): the original's
// boards stood upright under a camera pitched 25 deg down, so each was seen at a slant.
constexpr double kBoardTiltDeg = 15.0;

// Measured with tests/render/world_tool (detect): black squares 33-48 px wide, the nearer
// right-hand column largest; the bottom row low enough over the floor to stay clear of it.
constexpr std::array<BoardSpot, scene::kNumBoards> kSpots = {{
    {60, 190, 1.03, 15},
    {158, 194, 1.02, 15},
    {262, 192, 0.96, 15},  // bottom row
    {58, 108, 1.22, 15},
    {155, 108, 1.12, 15},
    {260, 110, 1.02, 15},  // middle row
    {62, 40, 1.30, 15},
    {157, 38, 1.20, 15},
    {258, 42, 1.08, 5},  // top row
}};

Vector3d heading() {
  return Vector3d(std::cos(kHeadYawDeg * kDeg), std::sin(kHeadYawDeg * kDeg), 0.0);
}

}  // namespace

scene::Pose camera_pose() {
  const double yaw = kHeadYawDeg * kDeg, pitch = kHeadPitchDeg * kDeg;
  const Vector3d z(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                   std::sin(pitch));
  const Vector3d x = z.cross(Vector3d::UnitZ()).normalized();
  scene::Pose p;
  p.R.col(0) = x;
  p.R.col(1) = z.cross(x);
  p.R.col(2) = z;
  p.p = kEye;
  return p;
}

const std::array<BoardSpot, scene::kNumBoards>& board_spots() { return kSpots; }

const std::array<scene::Pose, scene::kNumBoards>& board_poses() {
  static const std::array<scene::Pose, scene::kNumBoards> poses = [] {
    std::array<scene::Pose, scene::kNumBoards> out;
    const scene::Pose cam = camera_pose();
    const double f = 0.5 * kNominalHeight / std::tan(0.5 * kFovYDeg * kDeg);
    for (int k = 0; k < scene::kNumBoards; ++k) {
      const BoardSpot& s = kSpots[k];
      const Vector3d ray_cam((s.u - 0.5 * kNominalWidth) / f, (s.v - 0.5 * kNominalHeight) / f,
                             1.0);
      const Vector3d centre = cam.p + cam.R * (s.depth * ray_cam);
      // Facing the eye, then tilted toward upright about the board's horizontal axis and
      // turned about the vertical.
      Vector3d n = (cam.p - centre).normalized();
      const Vector3d across = Vector3d::UnitZ().cross(n).normalized();
      n = Eigen::AngleAxisd(-kBoardTiltDeg * kDeg, across) * n;
      n = Eigen::AngleAxisd(s.turn_deg * kDeg, Vector3d::UnitZ()) * n;
      const Vector3d x = Vector3d::UnitZ().cross(n).normalized();
      scene::Pose& p = out[k];
      p.R.col(0) = x;
      p.R.col(1) = n.cross(x);
      p.R.col(2) = n;
      p.p = centre;
    }
    return out;
  }();
  return poses;
}

Eigen::Vector2d from_heading(double along, double across) {
  const Vector3d h = heading();
  const Eigen::Vector2d left(-h.y(), h.x());
  return kEye.head<2>() + along * h.head<2>() + across * left;
}

Eigen::Vector2d to_heading(const Eigen::Vector2d& xy) {
  const Vector3d h = heading();
  const Eigen::Vector2d d = xy - kEye.head<2>();
  return {d.dot(h.head<2>()), d.dot(Eigen::Vector2d(-h.y(), h.x()))};
}

}  // namespace efference::sim::layout
