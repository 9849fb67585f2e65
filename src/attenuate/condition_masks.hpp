#pragma once
// Each attenuated condition's own mask and prediction error on a run's test set, after an
// epoch: the detection-agnostic measure the paper's conclusion proposes. For every condition
// the model predicts the test set (dropout off) with that condition's weights (the learned
// MIW, a fixed WSk, or a schedule's, schedule.hpp), and the prediction P (N,32,32) is
// compared with the target Y and with the arm's moving cells (the renderer's truth,
// /samples/source == 1):
//   main_masked  share of cells with P > threshold (the condition's mask);
//   flow_iou     IoU of that mask with the target's (Y > threshold); 0 when both are empty;
//   arm_iou      IoU of that mask with the arm's moving cells (only where the set has some);
//   val_main     mean of (P - Y)^2 over the cells: the condition's prediction error.
// The threshold is the job's [detect] threshold, the one that binarises the masks. The soft
// conditions attenuate with MIW's prediction and mask, so their rows equal MIW's.
// Deterministic: integer counts and double sums in sample order, whatever the thread count.
#include <optional>
#include <span>
#include <vector>

#include "attenuate/conditions.hpp"
#include "metrics/metrics.hpp"
#include "nn/model.hpp"
#include "train/samples.hpp"

namespace efference::attenuate {

struct ConditionMask {
  double main_masked = 0, flow_iou = 0, val_main = 0;
  std::optional<double> arm_iou;
};

// Per condition of `conditions` (raw gets an empty entry, as it has no mask); `test` is the
// run's scaled test set; `positions` its samples' places in their sequences
// (sequence_positions), needed by a ramp only.
std::vector<std::optional<ConditionMask>> condition_masks(nn::Model& model,
                                                          const train::SampleSet& test,
                                                          const std::vector<Condition>& conditions,
                                                          float threshold,
                                                          std::span<const double> positions = {});

// The rows of one condition's measure (metrics.csv: main_masked, flow_iou, arm_iou, val_main).
void append_mask_rows(const ConditionMask& m, const metrics::MetricRow& key,
                      std::vector<metrics::MetricRow>& rows);

}  // namespace efference::attenuate
