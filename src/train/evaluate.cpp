#include "train/evaluate.hpp"

#include <algorithm>

#include "train/checkpoint.hpp"
#include "train/trainer.hpp"

namespace efference::train {

SavedModel load_saved_model(const std::filesystem::path& checkpoint) {
  const Checkpoint c = read_checkpoint(checkpoint);
  std::string variant;
  nn::Model m = model_from_checkpoint(c, checkpoint, &variant);
  return SavedModel{std::move(m), variant, c.experiment, c.run, c.phase, c.epoch};
}

TestLosses evaluate_model(nn::Model& model, const SampleSet& test, float mask_threshold) {
  constexpr int kChunk = 256;
  BatchBuffer buf(kChunk);
  double total = 0, main = 0;
  std::int64_t masked = 0, count = 0;
  for (std::int64_t first = 0; first < test.count; first += kChunk) {
    const int k = static_cast<int>(std::min<std::int64_t>(kChunk, test.count - first));
    const nn::LossTerms t = model.evaluate(buf.range(test, first, k), mask_threshold);
    total += t.total, main += t.main_se, masked += t.main_masked, count += t.count;
  }
  const double cells = static_cast<double>(count) * kPixels;
  return {total / cells, main / cells, static_cast<double>(masked) / cells, count};
}

}  // namespace efference::train
