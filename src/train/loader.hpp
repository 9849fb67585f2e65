#pragma once
// Reads the trainer's parts of dataset files (data/dataset.hpp) into scaled SampleSets.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <utility>
#include <vector>

#include "data/split.hpp"
#include "train/loop.hpp"
#include "train/samples.hpp"

namespace efference::train {

// The train/test split has one home, data/split.hpp.
using data::Part;

// Throws InputError naming the file for a schema version, shape or value (NaN/Inf) that is
// not as expected. Joints and commands are left in degrees. With `with_source` the set also
// holds /samples/source (whose values the reader checks).
SampleSet load_part(const std::filesystem::path& path, Part part, bool with_source = false);

// Every phase's training set (the train parts of its collections, concatenated, then
// scaled) and the scaled test part of the test collection, with its source map; the same for
// each of `also` (DataView::also_tests). Phases naming the same files share one set in memory.
class TrainData {
 public:
  static TrainData load(const std::vector<std::vector<std::filesystem::path>>& phases,
                        const std::filesystem::path& test, Scaling scaling,
                        const std::vector<std::filesystem::path>& also = {});
  // Already in memory (tests, benchmarks): sets are scaled here.
  static TrainData from_sets(std::vector<SampleSet> phases, SampleSet test, Scaling scaling,
                             std::vector<SampleSet> also = {});
  DataView view() const;
  const SampleSet& test() const { return *test_; }
  const SampleSet& also_test(int i) const { return *also_.at(static_cast<std::size_t>(i)); }
  std::size_t bytes() const;

 private:
  std::vector<std::shared_ptr<const SampleSet>> phases_;
  std::shared_ptr<const SampleSet> test_;
  std::vector<std::shared_ptr<const SampleSet>> also_;
};

}  // namespace efference::train
