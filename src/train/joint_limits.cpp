#include "train/joint_limits.hpp"

namespace efference::train {

const JointLimits& joint_min_deg() {
  static const JointLimits v{-95, 0, -37, 15.5f, -90, -90, -20, 0, 10, 0, 0, 0, 0, 0, 0, 0};
  return v;
}

const JointLimits& joint_max_deg() {
  static const JointLimits v{10, 160.8f, 80,  106, 90,  0,  40,  60,
                             90, 90,     180, 90,  180, 90, 180, 270};
  return v;
}

}  // namespace efference::train
