#pragma once
// Training one run of the gated forward model (nn::Model), the library entry point the CLI
// (`efference train`) and the experiment runner (`efference run`) call.
//
//   train::RunSpec spec = ...;
//   train::train_run(spec, data, [&](train::EpochEnd& e) {
//     e.model.predict(...);             // attenuation and detection on e.test
//     e.rows.push_back({...});          // stored with the run's metrics and checkpoint
//   });
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "nn/model.hpp"
#include "train/checkpoint.hpp"
#include "train/loader.hpp"
#include "train/loop.hpp"

namespace efference::train {

struct EpochEnd {
  int phase, epoch;
  int experiment;  // the test set's: spec.experiment or one of spec.also_experiments
  const RunSpec& spec;
  // predict() is non-const in the nn contract; the hook must not change the parameters.
  nn::Model& model;
  const SampleSet& test;  // scaled test set of `experiment`
  const EpochMetrics& metrics;
  std::vector<MetricRow>& rows;  // add rows here (see LoopEpoch)
};

struct RunResult {
  LoopResult loop;
  std::vector<float> params;  // final weights
};

RunResult train_run(const RunSpec& spec, const TrainData& data,
                    const std::function<void(EpochEnd&)>& on_epoch = {},
                    Progress* progress = nullptr);

// The loop's end-of-epoch evaluation of `model` on `test` (scaled as the run's), with
// train_loss left 0: the values of the trainer's rows for that epoch (epoch_rows).
EpochMetrics evaluate_epoch(nn::Model& model, const SampleSet& test, int batch,
                            float mask_threshold);

// Hash of the model's tensor names and sizes (checkpoint compatibility).
std::uint64_t layout_hash(const nn::Model& m);

// A checkpoint's weights in whichever preset's layout they fit (nn::kVariants), for
// prediction; `variant` receives the preset's name. Throws InputError naming `path` when
// neither fits.
nn::Model model_from_checkpoint(const Checkpoint& c, const std::filesystem::path& path,
                                std::string* variant = nullptr);

}  // namespace efference::train
