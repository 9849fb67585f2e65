#pragma once
// Joint limits used to scale joints and commands to [0, 1].
#include <array>

namespace efference::train {

inline constexpr int kJoints = 16;
using JointLimits = std::array<float, kJoints>;

// The iCub simulator's left-arm limits in degrees (reference "Simulated world").
// sim::joint_min_deg()/joint_max_deg() declare the same numbers; they are kept here in this
// one place until efference_sim links, so the trainer does not depend on ODE.
const JointLimits& joint_min_deg();
const JointLimits& joint_max_deg();

}  // namespace efference::train
