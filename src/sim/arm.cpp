#include "sim/arm.hpp"

#include <cmath>

#include "robot/robot.hpp"
#include "sim/layout.hpp"

namespace efference::sim::arm {
namespace {

using V = Eigen::Vector3d;

std::array<Link, kJoints> make_links() {
  const V S = layout::kShoulder;
  const V E = S + V(0, 0, -0.152);            // elbow
  const V F = E + V(0, 0, -0.065);            // forearm split (pronation/supination axis runs here)
  const V W = E + V(0, 0, -0.137);            // wrist
  const V K = W + V(0, 0, -0.068);            // knuckles
  const V T0 = W + V(0.028, -0.008, -0.022);  // thumb base, on the front of the palm
  const V T1 = T0 + V(0.020, 0, 0), T2 = T1 + V(0.022, 0, 0);
  const V I = K + V(0.019, 0, 0), P = K + V(-0.019, 0, 0);
  const V& M = K;  // the middle finger's knuckle is the hand's
  const V X = V::UnitX(), Y = V::UnitY(), Z = V::UnitZ();
  const V down(0, 0, -1);
  const auto& R = robot::kHingeRatio;
  auto cap = [](const char* n, int parent, const V& anchor, const V& axis, double ratio, const V& a,
                const V& b, double r, double mass, double fmax) {
    return Link{n, parent, anchor, axis, ratio, Shape::Capsule, a, b, r, mass, fmax};
  };
  return {{
      cap("shoulder_pitch", -1, S, Y, R[0], S - 0.02 * Y, S + 0.02 * Y, 0.034, 0.30, 40),
      cap("shoulder_roll", 0, S, X, R[1], S, S + 0.035 * down, 0.031, 0.20, 40),
      cap("shoulder_yaw", 1, S, -Z, R[2], S + 0.035 * down, E, 0.029, 0.80, 20),
      cap("elbow", 2, E, -Y, R[3], E, F, 0.026, 0.35, 20),
      cap("wrist_prosup", 3, F, -Z, R[4], F, W + 0.01 * Z, 0.023, 0.25, 5),
      cap("wrist_pitch", 4, W, X, R[5], W, W + 0.004 * down, 0.019, 0.05, 5),
      Link{"wrist_yaw", 5, W, Y, R[6], Shape::Box, W + V(0, 0, -0.036), V(0.029, 0.011, 0.033), 0.0,
           0.15, 5},
      cap("finger_adduction", 6, P, Y, R[7], P, P + 0.006 * down, 0.008, 0.01, 1),
      cap("thumb_oppose", 6, T0, -Z, R[8], T0, T1, 0.009, 0.012, 1),
      cap("thumb_proximal", 8, T1, Y, R[9], T1, T2, 0.008, 0.01, 1),
      cap("thumb_distal", 9, T2, Y, R[10], T2, T2 + V(0.02, 0, 0), 0.007, 0.008, 0.5),
      cap("index_proximal", 6, I, -X, R[11], I, I + 0.026 * down, 0.008, 0.01, 1),
      cap("index_distal", 11, I + 0.026 * down, -X, R[12], I + 0.026 * down, I + 0.056 * down,
          0.007, 0.008, 0.5),
      cap("middle_proximal", 6, M, -X, R[13], M, M + 0.028 * down, 0.008, 0.01, 1),
      cap("middle_distal", 13, M + 0.028 * down, -X, R[14], M + 0.028 * down, M + 0.06 * down,
          0.007, 0.008, 0.5),
      cap("pinky", 7, P, -X, R[15], P + 0.006 * down, P + 0.05 * down, 0.007, 0.012, 0.5),
  }};
}

}  // namespace

const std::array<Link, kJoints>& links() {
  static const std::array<Link, kJoints> l = make_links();
  return l;
}

std::array<Eigen::Isometry3d, kJoints> forward_kinematics(const JointVector& q_deg) {
  std::array<Eigen::Isometry3d, kJoints> T;
  const auto& L = links();
  for (int j = 0; j < kJoints; ++j) {
    const double th = L[j].ratio * q_deg[j] * M_PI / 180.0;
    Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
    M.linear() = Eigen::AngleAxisd(th, L[j].axis).toRotationMatrix();
    M.translation() = L[j].anchor - M.linear() * L[j].anchor;
    T[j] = L[j].parent < 0 ? M : T[L[j].parent] * M;
  }
  return T;
}

}  // namespace efference::sim::arm
