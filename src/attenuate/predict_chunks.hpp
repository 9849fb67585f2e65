#pragma once
// The model's predictions of a test set under a condition, in fixed chunks of samples, for
// both detection paths: one buffer per condition, so a path may hold a chunk's predictions
// under every condition at once.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "attenuate/conditions.hpp"
#include "nn/model.hpp"
#include "train/samples.hpp"

namespace efference::attenuate {

inline constexpr int kPredictChunk = 256;

class PredictChunks {
 public:
  PredictChunks(nn::Model& model, const train::SampleSet& test,
                const std::vector<Condition>& conditions)
      : model_(model),
        test_(test),
        conditions_(conditions),
        buf_(kPredictChunk),
        pred_(conditions.size()) {}

  // Samples [first, first + kPredictChunk) (fewer at the end) under conditions[c]: (k, 32, 32).
  const std::vector<float>& predict(std::int64_t first, std::size_t c) {
    const int k = static_cast<int>(std::min<std::int64_t>(kPredictChunk, test_.count - first));
    return run(buf_.range(test_, first, k), c);
  }
  // Samples idx (at most kPredictChunk) under conditions[c]. A sample's prediction does not
  // depend on the others in its batch (board_crops_test checks it), so these are bit for
  // bit the predictions of the chunks above.
  const std::vector<float>& predict(std::span<const std::int64_t> idx, std::size_t c) {
    return run(buf_.gather(test_, idx), c);
  }

 private:
  const std::vector<float>& run(const nn::Batch& batch, std::size_t c) {
    std::vector<float>& p = pred_[c];
    p.resize(static_cast<std::size_t>(batch.size) * train::kPixels);
    const Condition& cond = conditions_[c];
    model_.predict(batch, p.data(), nullptr, cond.weights ? &*cond.weights : nullptr);
    return p;
  }

  nn::Model& model_;
  const train::SampleSet& test_;
  const std::vector<Condition>& conditions_;
  train::BatchBuffer buf_;
  std::vector<std::vector<float>> pred_;
};

}  // namespace efference::attenuate
