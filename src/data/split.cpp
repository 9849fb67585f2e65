#include "data/split.hpp"

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace efference::data {

std::int64_t split_index(std::int64_t n, std::span<const std::int32_t> episode) {
  if (n < 2)
    throw InputError("a collection needs at least 2 samples to split, has " + std::to_string(n));
  const std::int64_t n_test =
      std::max<std::int64_t>(1, std::llround(kTestFraction * static_cast<double>(n)));
  const std::int64_t target = n - n_test;
  if (static_cast<std::int64_t>(episode.size()) != n) return target;
  std::int64_t best = target, best_dist = n_test / 2 + 1;
  for (std::int64_t b = 1; b < n; ++b) {
    if (episode[static_cast<std::size_t>(b)] == episode[static_cast<std::size_t>(b - 1)]) continue;
    const std::int64_t d = std::abs(b - target);
    if (d < best_dist) best = b, best_dist = d;
  }
  return best;
}

std::int64_t split_index(std::int64_t n, std::int64_t episode_samples) {
  std::vector<std::int32_t> episode;
  if (episode_samples > 0) {
    episode.resize(static_cast<std::size_t>(std::max<std::int64_t>(n, 0)));
    for (std::int64_t i = 0; i < n; ++i)
      episode[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(i / episode_samples);
  }
  return split_index(n, episode);
}

std::pair<std::int64_t, std::int64_t> part_range(const DatasetInfo& info, Part part) {
  if (info.test_only) {
    if (part == Part::Train)
      throw InputError("holds only the test part of its collection (samples " +
                       std::to_string(info.first_sample) + " to " +
                       std::to_string(info.first_sample + info.samples) + " of " +
                       std::to_string(info.collection_samples) +
                       "; [dataset] test_only = true): it cannot be trained on");
    return {0, info.samples};
  }
  const std::int64_t cut = split_index(info.samples, info.episode_samples);
  return part == Part::Train ? std::pair{std::int64_t{0}, cut} : std::pair{cut, info.samples};
}

}  // namespace efference::data
