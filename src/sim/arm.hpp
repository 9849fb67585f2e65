#pragma once
// The iCub-like left arm as a tree of 16 hinge-jointed links, defined at the zero pose
// (every joint at 0: the arm hanging straight down, palm facing the body, thumb forward).
// Link j is moved by joint j. Sizes follow the iCub (upper arm 0.152 m, forearm 0.137 m,
// palm 0.07 m, fingers 0.05-0.06 m).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "sim/world.hpp"

namespace efference::sim::arm {

enum class Shape { Capsule, Box };

struct Link {
  const char* name;
  int parent;              // link index; -1 = the fixed torso (ODE's static environment)
  Eigen::Vector3d anchor;  // joint anchor, zero pose, world
  Eigen::Vector3d axis;    // joint axis, zero pose, world (unit)
  // Hinge angle = ratio * joint value. The coupled distal finger joints of the iCub count
  // both phalanges (limits up to 180-270 deg); one hinge here carries that range scaled to
  // at most 90 deg, so ODE's hinge stops stay inside (-180, 180).
  double ratio;
  Shape shape;
  Eigen::Vector3d a, b;  // capsule: axis end points; box: centre (a) and half extents (b)
  double radius;         // capsule radius
  double mass;           // kg
  double fmax;           // servo force bound, N m
};

const std::array<Link, kJoints>& links();

// World transform of each link frame for joint values q (degrees): rotation about the
// anchor by ratio * q, composed down the tree. At q = 0 every transform is the identity.
std::array<Eigen::Isometry3d, kJoints> forward_kinematics(const JointVector& q_deg);

}  // namespace efference::sim::arm
