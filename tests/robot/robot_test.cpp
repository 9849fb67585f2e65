#include "robot/robot.hpp"

#include <gtest/gtest.h>

namespace efference::robot {
namespace {

TEST(Robot, StartPoseLiesWithinTheJointLimits) {
  for (int j = 0; j < kJoints; ++j) {
    EXPECT_LT(kJointMinDeg[j], kJointMaxDeg[j]) << "joint " << j;
    EXPECT_GE(kStartPoseDeg[j], kJointMinDeg[j]) << "joint " << j;
    EXPECT_LE(kStartPoseDeg[j], kJointMaxDeg[j]) << "joint " << j;
  }
}

}  // namespace
}  // namespace efference::robot
