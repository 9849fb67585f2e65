#include "train/samples.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "core/error.hpp"

namespace efference::train {
namespace {

TEST(Shuffle, PermutationIsDeterministicAndDiffersPerEpochAndPhase) {
  const auto a = epoch_permutation(1000, 7, 0, 0);
  EXPECT_EQ(a, epoch_permutation(1000, 7, 0, 0));
  EXPECT_NE(a, epoch_permutation(1000, 7, 0, 1));
  EXPECT_NE(a, epoch_permutation(1000, 7, 1, 0));
  EXPECT_NE(a, epoch_permutation(1000, 8, 0, 0));
  auto sorted = a;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::int64_t> iota(1000);
  std::iota(iota.begin(), iota.end(), 0);
  EXPECT_EQ(sorted, iota);
}

TEST(Scaling, LimitsMapToUnitIntervalAndAsCodedFitsTheSet) {
  SampleSet s;
  s.resize(2);
  for (int k = 0; k < kJoints; ++k) {
    s.joints[k] = robot::kJointMinDeg[k];
    s.joints[kJoints + k] = robot::kJointMaxDeg[k];
    s.commands[k] = 0.5f * (robot::kJointMinDeg[k] + robot::kJointMaxDeg[k]);
    s.commands[kJoints + k] = robot::kJointMaxDeg[k];
  }
  SampleSet a = s;
  scale_inputs(a, Scaling::Limits);
  for (int k = 0; k < kJoints; ++k) {
    EXPECT_EQ(a.joints[k], 0.0f) << k;
    EXPECT_NEAR(a.joints[kJoints + k], 1.0f, 1e-6f) << k;
    EXPECT_NEAR(a.commands[k], 0.5f, 1e-6f) << k;
  }
  // As coded: min-max of this set, so the commands' midpoint row becomes 0 and a constant
  // column (none here) would become 0.
  SampleSet b = s;
  scale_inputs(b, Scaling::AsCoded);
  for (int k = 0; k < kJoints; ++k) {
    EXPECT_EQ(b.commands[k], 0.0f);
    EXPECT_EQ(b.commands[kJoints + k], 1.0f);
  }
  SampleSet c;
  c.resize(3);
  std::fill(c.joints.begin(), c.joints.end(), 12.0f);
  scale_inputs(c, Scaling::AsCoded);
  for (float x : c.joints) EXPECT_EQ(x, 0.0f);
  EXPECT_EQ(parse_scaling("as-coded"), Scaling::AsCoded);
  EXPECT_THROW(parse_scaling("minmax"), std::invalid_argument);
}

TEST(Batch, GatherDividesImagesBy255AndCopiesRows) {
  SampleSet s;
  s.resize(3);
  for (std::size_t i = 0; i < s.image.size(); ++i) s.image[i] = static_cast<std::uint8_t>(i % 256);
  for (std::size_t i = 0; i < s.flow.size(); ++i) s.flow[i] = static_cast<float>(i);
  for (std::size_t i = 0; i < s.joints.size(); ++i)
    s.joints[i] = static_cast<float>(i), s.commands[i] = -static_cast<float>(i);
  BatchBuffer buf(2);
  const std::int64_t idx[] = {2, 0};
  const nn::Batch b = buf.gather(s, idx);
  EXPECT_EQ(b.size, 2);
  EXPECT_EQ(b.image[0], static_cast<float>(s.image[2 * kPixels]) / 255.0f);
  EXPECT_EQ(b.image[kPixels + 255], 1.0f);
  EXPECT_EQ(b.flow[3], static_cast<float>(2 * kPixels + 3));
  EXPECT_EQ(b.joints[kJoints + 1], 1.0f);
  EXPECT_EQ(b.commands[5], -static_cast<float>(2 * kJoints + 5));
  const std::int64_t too_many[] = {0, 1, 2};
  EXPECT_THROW(buf.gather(s, too_many), std::invalid_argument);
}

}  // namespace
}  // namespace efference::train
