#pragma once
// The training loop of one run, over any model that offers train_step/evaluate on a flat
// parameter buffer (nn::Model in production, small stand-ins in the trainer's tests).
//
// Per phase, per epoch: shuffle (permutation from (run seed, phase, epoch); with
// RunSpec::replay a share of it replaced by earlier phases' samples, epoch_order()), batches
// of `batch` with the last partial batch kept, model.train_step + one Adam step per batch,
// evaluation on the test set, metrics, the caller's end-of-epoch hook (then the same for each
// of the other test sets, in order), then metrics and checkpoint written atomically. Weights and
// Adam state carry across phases.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/progress.hpp"
#include "metrics/metrics.hpp"
#include "nn/model.hpp"
#include "train/adam.hpp"
#include "train/samples.hpp"

namespace efference::train {

using metrics::MetricRow;

class LoopModel {
 public:
  virtual ~LoopModel() = default;
  virtual std::span<float> params() = 0;
  // Hash of tensor names and sizes: a checkpoint of another architecture is refused.
  virtual std::uint64_t layout_hash() const = 0;
  virtual nn::LossTerms train_step(const nn::Batch& b, std::uint64_t dropout_seed,
                                   std::span<float> grads) = 0;
  virtual nn::LossTerms evaluate(const nn::Batch& b, float mask_threshold) = 0;
};

// One run: what train_run builds and run_loop trains.
struct RunSpec {
  int experiment = 0, run = 0;
  // One per DataView::also_tests: the experiment its rows report as.
  std::vector<int> also_experiments;
  std::uint64_t seed = 0;  // the run seed (init from derive_seed(seed, "init"))
  nn::ModelOptions model;  // train_run's model; run_loop takes the model it is given
  int epochs = 10;         // per phase
  int batch = 32;
  // Share of each epoch's samples drawn from earlier phases' training sets, [0, 1)
  // (train.replay, job.hpp; epoch_order()). An epoch keeps its phase's sample count, so
  // its steps, train_loss divisor and progress units are the same as without replay.
  double replay = 0;
  AdamOptions adam;
  // Binarises the test set's output and target for main_masked, flow_iou and arm_iou: the
  // job's [detect] threshold, the one that binarises the attenuation masks.
  float mask_threshold = nn::kReferenceMaskThreshold;
  std::filesystem::path out_dir;  // checkpoint.bin and metrics.csv; empty: write nothing
  std::string config_hash;        // stored in, and checked against, the checkpoint
  bool resume = false;            // continue from out_dir/checkpoint.bin if present
  bool quiet = false;             // no per-epoch log line
  // What the end-of-epoch hook (detection) is worth on the progress line, in training
  // samples per epoch; 0: the hook is not counted. See run_loop.
  std::uint64_t hook_progress = 0;
  // Also keeps each epoch's weights apart (epoch_weights_path), for a later detection under
  // other settings at every epoch (`efference detect`, detection-only sweep variants).
  bool keep_epochs = false;
};

// Shared read-only by every run of a job.
struct DataView {
  std::vector<const SampleSet*> phases;  // training set of each phase
  const SampleSet* test = nullptr;
  // Evaluated (and given to the hook) after `test` every epoch; training never sees them.
  std::vector<const SampleSet*> also_tests;
};

// Losses per sample per pixel (sums / (samples * 1024), as Keras reports them); MIW means
// over the test set. main_active: share of the test set's main-output pixels above zero
// (0 exactly when the output ReLU is dead).
struct EpochMetrics {
  double train_loss = 0, val_loss = 0, val_main = 0, main_active = 0;
  // Share of the test set's main-output pixels above the attenuation threshold, and the IoU
  // of that mask with the target's (0 when both are empty).
  double main_masked = 0, flow_iou = 0;
  std::array<double, 3> val_aux{}, miw{};  // visual, proprio, motor
  // From the test set's source map (/samples/source), when it has one: the main output's
  // squared error per pixel on the arm's moving pixels and on the balls', and the IoU of the
  // output's mask (above the attenuation threshold) with the arm's moving pixels. Empty when
  // the set has no such pixels (DS1 has no balls): no row is written for an empty set, as
  // metrics.csv holds finite values only.
  std::optional<double> err_self, err_other, arm_iou;
};

struct LoopEpoch {
  int phase, epoch;
  int test;        // 0: DataView::test; i > 0: also_tests[i - 1]
  int experiment;  // the rows' experiment: RunSpec::experiment or also_experiments[i - 1]
  const EpochMetrics& metrics;
  // Rows the hook adds here (e.g. detection counts) are stored with the trainer's rows, in
  // metrics.csv and in the checkpoint, so they survive a resume.
  std::vector<MetricRow>& rows;
};

struct LoopResult {
  std::vector<MetricRow> metrics;  // all rows of the run (also those of resumed epochs)
  int epochs_trained = 0;          // in this call (0 if a finished run was resumed)
  std::uint64_t adam_steps = 0;
  // Wall seconds of this call in the training steps, the test-set evaluation and the hook
  // (detection): the split a run's log reports. Never part of the metrics or checkpoint.
  double train_seconds = 0, eval_seconds = 0, hook_seconds = 0;
};

inline constexpr const char* kCheckpointFile = "checkpoint.bin";
inline constexpr const char* kMetricsFile = "metrics.csv";

// RUN_DIR/epochs/p<P>-e<EE>.bin: a checkpoint of the weights after that epoch (no Adam
// state, no rows), written when RunSpec::keep_epochs asks for it.
std::filesystem::path epoch_weights_path(const std::filesystem::path& run_dir, int phase,
                                         int epoch);

// `progress` (may be null) is advanced by (train samples + spec.hook_progress) per epoch,
// in proportion to time: the training's share as batches go, the hook's once it returns.
// The split is the one this run measured in its previous epoch (in the first, the units'
// split), so the ETA counts the hook at its real cost, whatever hook_progress guessed.
// The hook runs before the epoch's checkpoint is written: a run killed in between repeats
// the epoch on resume, so the hook sees every epoch at least once, with identical results.
LoopResult run_loop(const RunSpec& spec, const DataView& data, LoopModel& model,
                    const std::function<void(LoopEpoch&)>& on_epoch = {},
                    Progress* progress = nullptr);

// The test set's losses and masks for the model as it is (train_loss from `train_sum` over
// `train_count` samples): what the loop measures after every epoch. Deterministic: fixed
// chunks of `batch` samples in sample order.
EpochMetrics evaluate_test(const SampleSet& test, LoopModel& model, int batch, float mask_threshold,
                           double train_sum, std::int64_t train_count);

// The trainer's rows for one epoch (train_loss, val_loss, val_main, val_aux_*, miw_*,
// main_active, main_masked, flow_iou, then err_self, err_other, arm_iou where present).
std::vector<MetricRow> epoch_rows(int experiment, int phase, int run, int epoch,
                                  const EpochMetrics& m);

}  // namespace efference::train
