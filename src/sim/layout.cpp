#include "sim/layout.hpp"

#include <cmath>

namespace efference::sim::layout {
namespace {

constexpr double kRampSlopeDeg = 25.0;    // surface rises away from the robot
constexpr double kRampHalfLength = 0.36;  // along the slope
constexpr double kRampHalfWidth = 0.37;
constexpr double kRampHalfThickness = 0.02;
constexpr double kBoardPitch = 0.235;  // centre-to-centre on the ramp
const Eigen::Vector2d kRampCentreXY(0.70, 0.35);

Ramp make_ramp() {
  const double s = kRampSlopeDeg * M_PI / 180.0;
  const Eigen::Vector3d centre(
      kRampCentreXY.x(), kRampCentreXY.y(),
      kTableTop + kRampHalfLength * std::sin(s) + kRampHalfThickness * std::cos(s));
  Eigen::Vector2d toward = (kRampCentreXY - kEye.head<2>()).normalized();
  const Eigen::Vector3d fwd(toward.x(), toward.y(), 0.0);
  const Eigen::Vector3d x = fwd.cross(Eigen::Vector3d::UnitZ());  // right, seen from the eye
  const Eigen::Vector3d y = std::cos(s) * fwd + std::sin(s) * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d z = x.cross(y);
  Ramp r;
  r.pose.R.col(0) = x;
  r.pose.R.col(1) = y;
  r.pose.R.col(2) = z;
  r.pose.p = centre;
  r.half_extents = Eigen::Vector3d(kRampHalfWidth, kRampHalfLength, kRampHalfThickness);
  return r;
}

}  // namespace

const Ramp& ramp() {
  static const Ramp r = make_ramp();
  return r;
}

const std::array<scene::Pose, scene::kNumBoards>& board_poses() {
  static const std::array<scene::Pose, scene::kNumBoards> poses = [] {
    std::array<scene::Pose, scene::kNumBoards> out;
    const Ramp& r = ramp();
    const Eigen::Vector3d x = r.pose.R.col(0), y = r.pose.R.col(1), z = r.pose.R.col(2);
    for (int i = 0; i < 3; ++i)      // i = 0: top row (far up the slope)
      for (int j = 0; j < 3; ++j) {  // j = 0: left column
        scene::Pose& p = out[3 * i + j];
        p.R = r.pose.R;
        // The board's front face lies on top of the ramp surface plus the board thickness.
        p.p = r.pose.p + (r.half_extents.z() + kBoardThickness) * z + (j - 1) * kBoardPitch * x +
              (1 - i) * kBoardPitch * y;
      }
    return out;
  }();
  return poses;
}

}  // namespace efference::sim::layout
