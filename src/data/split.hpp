#pragma once
// The train/test split of a collection (Table I footnote: 95% / 5%), with one home here so
// that the generator can write only a collection's test part and the trainer and the
// detector read the same samples.
#include <cstdint>
#include <span>
#include <utility>

#include "data/dataset.hpp"

namespace efference::data {

inline constexpr double kTestFraction = 0.05;

enum class Part { Train, Test };  // first 95% / last 5% of a collection (split_index)

// The first index of the test part of a collection of n samples: the last 5%, moved to the
// nearest episode boundary when one lies within half that distance (episode = per-sample
// episode index, may be empty). A contiguous tail, not a random 5%: with a random split every
// test frame would have its temporal neighbours (nearly the same image and joints) in the
// training set; the tail shares at most one adjacent pair with it, none at an episode cut.
std::int64_t split_index(std::int64_t n, std::span<const std::int32_t> episode = {});

// The same for a collection of fixed-length episodes (episode_samples; 0 = unknown, the cut
// is then not moved to an episode boundary): episode boundaries follow from the length.
std::int64_t split_index(std::int64_t n, std::int64_t episode_samples);

// [begin, end) of a part in the file `info` describes. A file that holds only the test part
// of its collection (info.test_only) is all test part, and has no train part: asking for it
// throws InputError.
std::pair<std::int64_t, std::int64_t> part_range(const DatasetInfo& info, Part part);

}  // namespace efference::data
