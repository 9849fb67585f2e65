#pragma once
// What the physics hands to the renderer each frame: a flat list of primitives in world
// coordinates (metres; z up), each with a gray level and an object id. The renderer knows
// nothing of ODE and the simulator nothing of pixels.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace efference::scene {

// Object ids: 0 = nothing (sky/far background). The ranges give the ground-truth class.
inline constexpr std::uint16_t kIdNone = 0;
inline constexpr std::uint16_t kIdTable = 1;
inline constexpr std::uint16_t kIdFloor = 2;
inline constexpr std::uint16_t kIdTorso = 3;        // robot body: static, never moves
inline constexpr std::uint16_t kIdBoardFirst = 10;  // board k (tag id k) has id 10 + k
inline constexpr int kNumBoards = 9;
inline constexpr std::uint16_t kIdArmFirst = 100;  // arm/hand link j has id 100 + j
inline constexpr std::uint16_t kIdArmLast = 199;
inline constexpr std::uint16_t kIdBallFirst = 1000;  // ball b has id 1000 + b

enum class Source : std::uint8_t { Static = 0, Arm = 1, Ball = 2 };

inline Source source_of(std::uint16_t id) {
  if (id >= kIdBallFirst) return Source::Ball;
  if (id >= kIdArmFirst && id <= kIdArmLast) return Source::Arm;
  return Source::Static;
}
inline int board_of(std::uint16_t id) {
  return (id >= kIdBoardFirst && id < kIdBoardFirst + kNumBoards) ? id - kIdBoardFirst : -1;
}

// Rigid transform body -> world.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

struct Box {
  Pose pose;
  Eigen::Vector3d half_extents;
  float gray;  // albedo in [0, 1]
  std::uint16_t id;
};

// Capsule along the body's local z axis: a cylinder of half_length with hemispherical caps.
struct Capsule {
  Pose pose;
  double radius;
  double half_length;
  float gray;
  std::uint16_t id;
};

struct Sphere {
  Eigen::Vector3d center;
  double radius;
  float gray;
  std::uint16_t id;
};

// A square board in its local xy plane, facing local +z, side `size` metres, carrying the
// AprilTag tag36h11 `tag_id` centred on it (tag edge = tag_fraction * size, including the
// tag's own white border ring).
struct MarkerBoard {
  Pose pose;
  double size;
  double tag_fraction;
  int tag_id;
  std::uint16_t id;
};

struct Scene {
  std::vector<Box> boxes;
  std::vector<Capsule> capsules;
  std::vector<Sphere> spheres;
  std::vector<MarkerBoard> boards;
};

// Pinhole camera. Camera frame as OpenCV: x right, y down, z forward (optical axis).
struct Camera {
  Pose pose;  // camera -> world
  double fov_y_deg;
  // Unit light direction (world, pointing from the surface toward the light) for shading.
  Eigen::Vector3d light_dir = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  double ambient = 0.35;
};

}  // namespace efference::scene
