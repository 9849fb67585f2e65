#pragma once
// The model's predictions of a test set under a condition, in fixed chunks of samples, for
// both detection paths: one buffer per condition, so a path may hold a chunk's predictions
// under every condition at once.
#include <algorithm>
#include <cstdint>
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
    std::vector<float>& p = pred_[c];
    p.resize(static_cast<std::size_t>(k) * train::kPixels);
    const Condition& cond = conditions_[c];
    model_.predict(buf_.range(test_, first, k), p.data(), nullptr,
                   cond.weights ? &*cond.weights : nullptr);
    return p;
  }

 private:
  nn::Model& model_;
  const train::SampleSet& test_;
  const std::vector<Condition>& conditions_;
  train::BatchBuffer buf_;
  std::vector<std::vector<float>> pred_;
};

}  // namespace efference::attenuate
