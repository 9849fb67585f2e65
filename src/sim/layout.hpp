#pragma once
// Where things stand in the world (metres, z up, x forward from the robot, y to its left).
// Shared by the physics (collision geoms), the scene lists and the tests.
//
// The layout gives our robot's camera the picture the authors' left camera saw
// (shared/reference/authors-scene.md, a screenshot of their simulator): nine boards floating
// in the air in a loose 3x3 grid over the whole image, at different depths (the right-hand
// column nearer and larger), no table, a floor below, and the babbling hand large in the
// middle of the view, passing in front of the middle and bottom rows. The authors' world
// coordinates belong to a simulator we do not run; the boards here are placed from the image
// instead: each at a pixel of the nominal camera and a depth along its ray.
#include <Eigen/Core>
#include <array>

#include "scene/scene.hpp"

namespace efference::sim::layout {

// Left shoulder joint centre (the three shoulder axes meet here, as on the iCub).
inline const Eigen::Vector3d kShoulder(0.0, 0.11, 0.72);

// Head camera (left eye). The head is fixed, turned left and down toward the space beside
// the body where the babbling hand spends most of its time. Measured over 1,000 babbling
// frames (tests/render/world_tool aim): the palm's centre is 0.21-0.54 m from the eye (5-95%)
// and mostly left of the shoulder; looking straight ahead instead, the hand
// was in view in 66% of the frames and covered 2% of the image, here in about 80% and 7%.
inline const Eigen::Vector3d kEye(0.02, 0.05, 0.98);
inline constexpr double kHeadYawDeg = 52.0;     // to the left of straight ahead
inline constexpr double kHeadPitchDeg = -42.0;  // below the horizon
// The simulator camera of the original: 320x240 with fx = fy = 257.34 px, a vertical field of
// view of 50 deg ([camera] fov_y_deg). Boards are placed for this nominal camera.
inline constexpr double kFovYDeg = 50.0;
inline constexpr int kNominalWidth = 320, kNominalHeight = 240;

// Camera -> world pose of the head camera (OpenCV camera frame: x right, y down, z forward).
scene::Pose camera_pose();

inline constexpr double kBoardSize = 0.2;  // boards 0.2 x 0.2 m as in the original
// The tag (tag36h11 with its one-cell white ring) fills the board: black square 0.16 m, the
// original's ArUco black square being 0.167 m of its 0.2 m board.
inline constexpr double kTagFraction = 1.0;
inline constexpr double kBoardThickness = 0.01;

// Board k (tag id k): pixel of its centre in the nominal camera, depth along the optical axis
// (m), and its turn about the vertical away from facing the eye (deg). Ids 0-2 are the bottom
// row, 3-5 the middle, 6-8 the top, left to right, as in the original's image; the original
// turned boards 0-7 by 65 deg and board 8 by 45 deg in a head turned 40 deg, i.e. 15 and 5 deg
// away from facing the eye.
struct BoardSpot {
  double u, v, depth, turn_deg;
};
const std::array<BoardSpot, scene::kNumBoards>& board_spots();
// Board k poses: local z = board normal toward the camera, local x to the right in the image,
// local y up.
const std::array<scene::Pose, scene::kNumBoards>& board_poses();

// Balls are dropped from above points of this region, given in the head's horizontal frame:
// distance from the eye along the head's heading and offset across it (left positive). It
// spans the space between the hand and the bottom boards, so falling balls pass close to the
// eye (large occluders) and come to rest on the floor in view, in front of the bottom row.
inline constexpr double kDropAlong0 = 0.20, kDropAlong1 = 0.60;
inline constexpr double kDropAcross0 = -0.25, kDropAcross1 = 0.25;
// The original's drop footprints, in the robot's base frame: U(a, b) metres forward of the
// base and U(a, b) to its left, the same range for both. The original dropped at x, z ~
// U(0, 0.3) (DS2) and U(0.1, 0.4) (DS3) in a frame with its origin on the floor under the
// robot; analysis/SCENE.md maps it into ours.
inline constexpr std::array<double, 2> kAuthorsFootprintDs2{0.0, 0.3};
inline constexpr std::array<double, 2> kAuthorsFootprintDs3{0.1, 0.4};
// BallsForm::Authors drops within both footprints at their common corner nearest the eye,
// where a falling ball is seen largest: the place calibrated on the validation-loss ratios of
// exps. 1-3 (analysis/SCENE.md, "Calibration").
inline constexpr std::array<double, 2> kAuthorsDrop{0.1, 0.2};
// BallsForm::InView's DS2 region (head frame): close to the eye and inside the view.
inline constexpr double kInViewDs2Along0 = 0.1, kInViewDs2Along1 = 0.3;
inline constexpr double kInViewDs2Across = 0.1;
// A ball that rolls out of this floor region (same frame) is re-dropped.
inline constexpr double kKeepAlong0 = 0.10, kKeepAlong1 = 1.20;
inline constexpr double kKeepAcross = 0.55;
// World (x, y) of a point given in the head's horizontal frame, and back.
Eigen::Vector2d from_heading(double along, double across);
Eigen::Vector2d to_heading(const Eigen::Vector2d& xy);

}  // namespace efference::sim::layout
