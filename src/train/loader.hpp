#pragma once
// Reads the trainer's parts of dataset files (data/dataset.hpp) into scaled SampleSets.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <utility>
#include <vector>

#include "train/loop.hpp"
#include "train/samples.hpp"

namespace efference::train {

enum class Part { Train, Test };  // first 95% / last 5% of a collection (split_index)

// [begin, end) of a part in a collection of `samples` (episodes of `episode_samples`; 0 =
// unknown, the cut is then not moved to an episode boundary).
std::pair<std::int64_t, std::int64_t> part_range(std::int64_t samples, std::int64_t episode_samples,
                                                 Part part);

// Throws InputError naming the file for a schema version, shape or value (NaN/Inf) that is
// not as expected. Joints and commands are left in degrees.
SampleSet load_part(const std::filesystem::path& path, Part part);

// Every phase's training set (the train parts of its collections, concatenated, then
// scaled) and the scaled test part of the test collection. Phases naming the same files
// share one set in memory.
class TrainData {
 public:
  static TrainData load(const std::vector<std::vector<std::filesystem::path>>& phases,
                        const std::filesystem::path& test, Scaling scaling);
  // Already in memory (tests, benchmarks): sets are scaled here.
  static TrainData from_sets(std::vector<SampleSet> phases, SampleSet test, Scaling scaling);
  DataView view() const;
  const SampleSet& test() const { return *test_; }
  std::size_t bytes() const;

 private:
  std::vector<std::shared_ptr<const SampleSet>> phases_;
  std::shared_ptr<const SampleSet> test_;
};

}  // namespace efference::train
