#include "train/samples.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <vector>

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

SampleSet sized(std::int64_t n) {
  SampleSet s;
  s.resize(n);
  return s;
}

// Set `own` in epoch_permutation()'s order (run seed 7).
std::vector<SampleRef> plain(const SampleSet* own, int phase, int epoch) {
  std::vector<SampleRef> order;
  for (std::int64_t i : epoch_permutation(own->count, 7, phase, epoch)) order.push_back({own, i});
  return order;
}

// Without replay (or with nothing to replay) an epoch's order is the phase's set in
// epoch_permutation()'s order, as it was before replay existed.
TEST(Replay, OffOrNothingToReplayKeepsThePermutation) {
  const SampleSet a = sized(100), b = sized(60);
  const std::vector<const SampleSet*> phases = {&a, &b, &a, &a};
  for (int phase = 0; phase < 4; ++phase)
    for (int epoch = 0; epoch < 3; ++epoch)
      EXPECT_EQ(epoch_order(phases, phase, 0.0, 7, epoch),
                plain(phases[static_cast<std::size_t>(phase)], phase, epoch))
          << phase;
  // Phase 0 has no earlier phase; a phase after phases on its own set only has an empty pool.
  EXPECT_EQ(epoch_order(phases, 0, 0.5, 7, 1), plain(&a, 0, 1));
  const std::vector<const SampleSet*> same = {&a, &a};
  EXPECT_TRUE(replay_pool(same, 1).empty());
  EXPECT_EQ(epoch_order(same, 1, 0.5, 7, 1), plain(&a, 1, 1));
}

TEST(Replay, CountIsTheFloorAndKeepsOneOwnSample) {
  EXPECT_EQ(replay_count(100, 0.0), 0);
  EXPECT_EQ(replay_count(100, 0.2), 20);
  EXPECT_EQ(replay_count(99, 0.2), 19);  // floor(19.8)
  EXPECT_EQ(replay_count(3, 0.3), 0);
  EXPECT_EQ(replay_count(10, 0.999999), 9);
  EXPECT_EQ(replay_count(1, 0.9), 0);
}

TEST(Replay, DrawsTheCountFromEarlierPhasesOnlyEachSetOnce) {
  const SampleSet a = sized(100), b = sized(50), c = sized(80), d = sized(40);
  const std::vector<const SampleSet*> phases = {&a, &b, &a, &c, &d};
  EXPECT_EQ(replay_pool(phases, 1), std::vector<const SampleSet*>{&a});
  EXPECT_EQ(replay_pool(phases, 2), std::vector<const SampleSet*>{&b});  // not its own a
  EXPECT_EQ(replay_pool(phases, 3), (std::vector<const SampleSet*>{&a, &b}));
  const auto order = epoch_order(phases, 3, 0.25, 7, 2);
  ASSERT_EQ(order.size(), 80u);  // the phase's own count: replay replaces, it does not add
  std::vector<std::int64_t> own;
  std::int64_t from_a = 0, from_b = 0;
  for (const SampleRef& r : order) {
    ASSERT_TRUE(r.set == &a || r.set == &b || r.set == &c);
    ASSERT_GE(r.index, 0);
    ASSERT_LT(r.index, r.set->count);
    if (r.set == &c) own.push_back(r.index);
    from_a += r.set == &a, from_b += r.set == &b;
  }
  EXPECT_EQ(from_a + from_b, 20);  // floor(0.25 * 80)
  EXPECT_GT(from_a, 0);
  EXPECT_GT(from_b, 0);
  // The own samples are the first 60 of the epoch's shuffle, each once.
  auto first = epoch_permutation(80, 7, 3, 2);
  first.resize(60);
  std::sort(first.begin(), first.end());
  std::sort(own.begin(), own.end());
  EXPECT_EQ(own, first);
  // The replayed samples are mixed in, not appended: some lie in the first 60 places.
  bool mixed = false;
  for (std::size_t i = 0; i < 60; ++i) mixed = mixed || order[i].set != &c;
  EXPECT_TRUE(mixed);
  // Seeded by (run seed, phase, epoch) alone.
  EXPECT_EQ(order, epoch_order(phases, 3, 0.25, 7, 2));
  EXPECT_NE(order, epoch_order(phases, 3, 0.25, 7, 3));
  EXPECT_NE(order, epoch_order(phases, 3, 0.25, 8, 2));
  // Over many epochs the pool's samples come in proportion to the sets' sizes (100 : 50).
  std::int64_t many_a = 0, many = 0;
  for (int e = 0; e < 200; ++e)
    for (const SampleRef& r : epoch_order(phases, 4, 0.5, 3, e))
      if (r.set != &d) many_a += r.set == &a, ++many;
  EXPECT_EQ(many, 200 * 20);
  EXPECT_NEAR(static_cast<double>(many_a) / static_cast<double>(many), 100.0 / 230, 0.03);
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

  // Across sets: the same bytes as from one set; the source map only if every set has one.
  SampleSet t = s;
  t.source.assign(static_cast<std::size_t>(t.count) * kPixels, 1);
  BatchBuffer one(2), two(2);
  const nn::Batch x = one.gather(s, idx);
  const SampleRef refs[] = {{&s, 2}, {&t, 0}};
  const nn::Batch y = two.gather(refs);
  EXPECT_EQ(y.size, 2);
  EXPECT_EQ(0, std::memcmp(x.image, y.image, 2 * kPixels * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(x.flow, y.flow, 2 * kPixels * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(x.joints, y.joints, 2 * kJoints * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(x.commands, y.commands, 2 * kJoints * sizeof(float)));
  EXPECT_EQ(y.source, nullptr);
  const SampleRef with_source[] = {{&t, 1}, {&t, 2}};
  EXPECT_NE(two.gather(with_source).source, nullptr);
  const SampleRef three[] = {{&s, 0}, {&s, 1}, {&t, 2}};
  EXPECT_THROW(two.gather(three), std::invalid_argument);
}

}  // namespace
}  // namespace efference::train
