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
  // The same chunk under every condition c with wanted[c] at once: the encoders run once,
  // and each prediction is bit for bit the one above (model_test checks it). [c]: (k, 32,
  // 32), or null where not wanted.
  std::vector<const float*> predict_each(std::int64_t first, const std::vector<bool>& wanted) {
    const int k = static_cast<int>(std::min<std::int64_t>(kPredictChunk, test_.count - first));
    return run_each(buf_.range(test_, first, k), wanted);
  }
  // Samples idx (at most kPredictChunk). A sample's prediction does not depend on the others
  // in its batch (board_crops_test checks it), so these are bit for bit the chunks' above.
  std::vector<const float*> predict_each(std::span<const std::int64_t> idx,
                                         const std::vector<bool>& wanted) {
    return run_each(buf_.gather(test_, idx), wanted);
  }

 private:
  const std::vector<float>& run(const nn::Batch& batch, std::size_t c) {
    std::vector<bool> one(conditions_.size(), false);
    one[c] = true;
    run_each(batch, one);
    return pred_[c];
  }

  std::vector<const float*> run_each(const nn::Batch& batch, const std::vector<bool>& wanted) {
    std::vector<const std::array<float, 3>*> weights;
    std::vector<float*> outs;
    std::vector<const float*> result(conditions_.size(), nullptr);
    weights.reserve(conditions_.size());
    outs.reserve(conditions_.size());
    for (std::size_t c = 0; c < conditions_.size(); ++c) {
      if (!wanted[c]) continue;
      std::vector<float>& p = pred_[c];
      p.resize(static_cast<std::size_t>(batch.size) * train::kPixels);
      weights.push_back(conditions_[c].weights ? &*conditions_[c].weights : nullptr);
      outs.push_back(p.data());
      result[c] = p.data();
    }
    model_.predict_each(batch, weights, outs);
    return result;
  }

  nn::Model& model_;
  const train::SampleSet& test_;
  const std::vector<Condition>& conditions_;
  train::BatchBuffer buf_;
  std::vector<std::vector<float>> pred_;
};

}  // namespace efference::attenuate
