// The train/test split: one home for the trainer, the detector and the generator's
// test-only files.
#include "data/split.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "core/error.hpp"

namespace efference::data {
namespace {

TEST(Split, LastFivePercentIsTheTestPart) {
  EXPECT_EQ(split_index(25000), 23750);  // 1,250 test samples (Table I footnote)
  EXPECT_EQ(split_index(600), 570);
  EXPECT_EQ(split_index(2), 1);  // never an empty part
  EXPECT_THROW(split_index(1), InputError);
}

TEST(Split, SnapsToANearbyEpisodeBoundary) {
  auto episodes = [](std::int64_t n, std::int64_t len) {
    std::vector<std::int32_t> e(static_cast<std::size_t>(n));
    for (std::int64_t i = 0; i < n; ++i)
      e[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(i / len);
    return e;
  };
  EXPECT_EQ(split_index(25000, episodes(25000, 1250)), 23750);   // already a boundary
  EXPECT_EQ(split_index(25000, episodes(25000, 1000)), 24000);   // 250 away, within 625
  EXPECT_EQ(split_index(25000, episodes(25000, 5000)), 23750);   // 20000 is too far
  EXPECT_EQ(split_index(25000, episodes(25000, 25000)), 23750);  // one episode
}

TEST(Split, FixedEpisodesGiveTheSameCutAsTheirIndex) {
  for (std::int64_t n : {600, 8000, 25000, 1001})
    for (std::int64_t len : {0, 100, 500, 1000}) {
      std::vector<std::int32_t> e;
      if (len > 0)
        for (std::int64_t i = 0; i < n; ++i) e.push_back(static_cast<std::int32_t>(i / len));
      EXPECT_EQ(split_index(n, len), split_index(n, e)) << n << " " << len;
    }
}

TEST(Split, ATestOnlyFileIsAllTestPartAndHasNoTrainPart) {
  DatasetInfo whole;
  whole.samples = 8000;
  whole.episode_samples = 500;
  EXPECT_EQ(part_range(whole, Part::Train), (std::pair<std::int64_t, std::int64_t>{0, 7500}));
  EXPECT_EQ(part_range(whole, Part::Test), (std::pair<std::int64_t, std::int64_t>{7500, 8000}));
  DatasetInfo tail = whole;
  tail.test_only = true;
  tail.first_sample = 7500;
  tail.collection_samples = 8000;
  tail.samples = 500;
  EXPECT_EQ(part_range(tail, Part::Test), (std::pair<std::int64_t, std::int64_t>{0, 500}));
  EXPECT_THROW(part_range(tail, Part::Train), InputError);
}

}  // namespace
}  // namespace efference::data
