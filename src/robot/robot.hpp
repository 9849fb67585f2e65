#pragma once
// The robot as every stage sees it, without ODE: the iCub simulator's left arm (16 joints
// in the reference's order, in degrees) and the network's image side. The simulator builds
// the arm from these numbers and the trainer scales joints and commands by them.
#include <array>

namespace efference::robot {

inline constexpr int kJoints = 16;  // proprioception and motor command width
using JointVector = std::array<float, kJoints>;

// Joint limits and start pose of the reference ("Simulated world").
inline constexpr JointVector kJointMinDeg = {-95, 0, -37, 15.5, -90, -90, -20, 0,
                                             10,  0, 0,   0,    0,   0,   0,   0};
inline constexpr JointVector kJointMaxDeg = {10, 160.8, 80,  106, 90,  0,  40,  60,
                                             90, 90,    180, 90,  180, 90, 180, 270};
inline constexpr JointVector kStartPoseDeg = {-80, 16,   30,   65,  -5,   0,   0,    58.8,
                                              20,  19.8, 19.8, 9.9, 10.8, 9.9, 10.8, 10.8};

// Degrees of link rotation per degree of joint reading: the coupled distal finger joints
// turn their link by half (or a third) of the reading, as the reference's hand does.
inline constexpr std::array<double, kJoints> kHingeRatio = {1, 1, 1,   1, 1,   1, 1,   1,
                                                            1, 1, 0.5, 1, 0.5, 1, 0.5, 1.0 / 3.0};

// The network's image side: its input, the flow target, the predicted masks.
inline constexpr int kImage = 32;
inline constexpr int kPixels = kImage * kImage;

}  // namespace efference::robot
