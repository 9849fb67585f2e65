#pragma once
// Where things stand in the world (metres, z up, x forward from the robot, y to its left).
// Shared by the physics (collision geoms), the scene lists and the tests.
#include <Eigen/Core>
#include <array>

#include "scene/scene.hpp"

namespace efference::sim::layout {

inline constexpr double kTableTop = 0.45;
// Table box: x, y ranges (its top at kTableTop, down to the floor at z = 0).
inline constexpr double kTableX0 = 0.12, kTableX1 = 1.00;
inline constexpr double kTableY0 = -0.50, kTableY1 = 0.90;

// Left shoulder joint centre (the three shoulder axes meet here, as on the iCub).
inline const Eigen::Vector3d kShoulder(0.0, 0.11, 0.72);

inline constexpr double kBoardSize = 0.2;    // boards 0.2 x 0.2 m as in the original
inline constexpr double kTagFraction = 0.8;  // tag (with its white ring) 0.16 m
inline constexpr double kBoardThickness = 0.01;

// The boards stand on a ramp (a lectern on the table) facing the head camera.
struct Ramp {
  scene::Pose pose;              // ramp frame: x across, y up the slope, z = surface normal
  Eigen::Vector3d half_extents;  // box below the boards
};
const Ramp& ramp();
// Board k (tag id k) poses: local z = board normal toward the camera.
const std::array<scene::Pose, scene::kNumBoards>& board_poses();

// Head camera (left eye): position and the point it looks at (field of view: [camera]
// fov_y_deg, 60). The camera frames the hand's workspace in front of the boards, so the
// babbling arm is large in view and passes in front of the markers. Measured over babbling
// frames (tests/render/world_tool) and 25,000-sample DS1 sets:
//   first layout (boards at 0.74 m, look-at (0.70, 0.35, 0.56), fov 52): hand in view in 45%
//     of the frames, the arm at the bottom edge, mean squared flow target 1.3e-5; the model's
//     output stayed dead in 3 of 4 training runs;
//   this layout (boards at 0.70 m): hand in view in 66%, 8.72 of 9 markers detected per
//     frame, mean squared flow 3.1e-5;
//   boards at 0.55-0.60 m cover more markers (8.4-8.6 detected) but the arm jams against the
//     ramp (commanded motion blocked in 4-20% of the frames, joints jolted past their stops).
inline const Eigen::Vector3d kEye(0.02, 0.05, 0.98);
inline const Eigen::Vector3d kLookAt(0.50, 0.30, 0.58);

// Balls are dropped above points of this table region (x, y), which the camera sees.
inline constexpr double kDropX0 = 0.25, kDropX1 = 0.75;
inline constexpr double kDropY0 = 0.00, kDropY1 = 0.60;

}  // namespace efference::sim::layout
