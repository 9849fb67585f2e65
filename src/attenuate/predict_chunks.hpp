#pragma once
// The model's predictions of a test set under a condition, in fixed chunks of samples, for
// both detection paths: one buffer per condition, so a path may hold a chunk's predictions
// under every condition at once. The schedules' predictions are ConditionPredictor's.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "attenuate/conditions.hpp"
#include "attenuate/schedule.hpp"
#include "nn/model.hpp"
#include "train/samples.hpp"

namespace efference::attenuate {

inline constexpr int kPredictChunk = 256;

class PredictChunks {
 public:
  // `positions`: per test sample, its place in its sequence (sequence_positions), for the
  // ramps; `threshold` binarises MIW's prediction for the switches (schedule.hpp).
  PredictChunks(nn::Model& model, const train::SampleSet& test,
                const std::vector<Condition>& conditions, std::span<const double> positions,
                float threshold)
      : model_(model),
        test_(test),
        predictor_(conditions, positions, threshold),
        buf_(kPredictChunk),
        pred_(conditions.size()),
        outs_(conditions.size(), nullptr) {}

  // Samples [first, first + kPredictChunk) (fewer at the end) under conditions[c]: (k, 32, 32).
  const std::vector<float>& predict(std::int64_t first, std::size_t c) {
    std::vector<bool> one(pred_.size(), false);
    one[c] = true;
    predict_each(first, one);
    return pred_[c];
  }
  // The same chunk under every condition c with wanted[c] at once: the encoders run once,
  // and each prediction is bit for bit the one above (model_test checks it). [c]: (k, 32,
  // 32), or null where not wanted.
  std::vector<const float*> predict_each(std::int64_t first, const std::vector<bool>& wanted) {
    const int k = static_cast<int>(std::min<std::int64_t>(kPredictChunk, test_.count - first));
    range_.resize(static_cast<std::size_t>(k));
    for (int j = 0; j < k; ++j) range_[static_cast<std::size_t>(j)] = first + j;
    return run_each(buf_.range(test_, first, k), range_, wanted);
  }
  // Samples idx (at most kPredictChunk). A sample's prediction does not depend on the others
  // in its batch (board_crops_test checks it), so these are bit for bit the chunks' above.
  std::vector<const float*> predict_each(std::span<const std::int64_t> idx,
                                         const std::vector<bool>& wanted) {
    return run_each(buf_.gather(test_, idx), idx, wanted);
  }

 private:
  std::vector<const float*> run_each(const nn::Batch& batch, std::span<const std::int64_t> idx,
                                     const std::vector<bool>& wanted) {
    std::vector<const float*> result(pred_.size(), nullptr);
    for (std::size_t c = 0; c < pred_.size(); ++c) {
      outs_[c] = nullptr;
      if (!wanted[c]) continue;
      pred_[c].resize(static_cast<std::size_t>(batch.size) * train::kPixels);
      outs_[c] = pred_[c].data();
      result[c] = pred_[c].data();
    }
    predictor_.predict(model_, batch, idx, wanted, outs_);
    return result;
  }

  nn::Model& model_;
  const train::SampleSet& test_;
  ConditionPredictor predictor_;
  train::BatchBuffer buf_;
  std::vector<std::vector<float>> pred_;
  std::vector<float*> outs_;
  std::vector<std::int64_t> range_;
};

}  // namespace efference::attenuate
