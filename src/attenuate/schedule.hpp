#pragma once
// The predictions of test samples under the attenuated conditions, the time-varying ones
// (conditions.hpp: ramp_WSa_WSb, switch_WSa_WSb) among them, for the detection
// (predict_chunks.hpp) and condition_masks alike, so both see the same predictions:
//   MIW, WSk  Model::predict_each with the learned or the fixed weights;
//   ramp      a per-sample weighting: each sample's set at its place in its test sequence;
//   switch    each sample's prediction under WSa or under WSb, copied, as the sample's MIW
//             prediction decides (switch_takes_second).
// One encoder pass serves every condition of a batch. A sample's prediction does not depend
// on the others in its batch, so a ramp's sample at either end of its sequence, and every
// switch sample, equals the fixed set's prediction bit for bit. Deterministic for any thread
// count: the rule is per sample, on that sample's prediction.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "attenuate/conditions.hpp"
#include "nn/model.hpp"

namespace efference::attenuate {

// Per test sample, its place in its test sequence, 0 at the first frame and 1 at the last:
// f / (n - 1) for frame f of n, 0 when n = 1. A sequence is a run of consecutive samples with
// the same episode index (the test part's /samples/episode; an episode's samples are
// contiguous), so a test part that begins inside an episode begins a sequence there.
std::vector<double> sequence_positions(std::span<const std::int32_t> episode);

// A ramp's weights at place a: (1 - a) first + a second, exactly first at 0 and second at 1.
std::array<float, 3> ramp_weights(const Schedule& s, double a);

// The switch rule on one sample's MIW prediction (32x32): whether more than `share` of its
// cells lie above `threshold` (the mask the MIW condition attenuates with), so that the sample
// takes the second set.
bool switch_takes_second(const float* miw_prediction, float threshold, float share);

class ConditionPredictor {
 public:
  // `conditions` and `positions` (per test sample, sequence_positions) must outlive it;
  // `threshold` binarises the MIW prediction for the switch rule.
  ConditionPredictor(const std::vector<Condition>& conditions, std::span<const double> positions,
                     float threshold);
  // The batch's rows are test samples `samples` (batch.size of them). For every condition c
  // with wanted[c] (attenuated), its prediction into out[c], (batch.size, 32, 32).
  void predict(nn::Model& model, const nn::Batch& batch, std::span<const std::int64_t> samples,
               const std::vector<bool>& wanted, std::span<float* const> out);

 private:
  // conditions_[c]'s (a ramp's) sets for the batch's samples, in ramp_[c].
  const std::array<float, 3>* ramp_sets(std::size_t c, std::span<const std::int64_t> samples);

  const std::vector<Condition>& conditions_;
  std::span<const double> positions_;
  float threshold_;
  std::vector<std::vector<std::array<float, 3>>> ramp_;  // per condition, the batch's sets
  std::vector<std::vector<float>> helper_;  // MIW, then per switch condition WSa and WSb
  std::vector<nn::Weighting> weights_;
  std::vector<float*> outs_;
};

}  // namespace efference::attenuate
