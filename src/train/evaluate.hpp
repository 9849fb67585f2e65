#pragma once
// A saved run's model on another test set: the losses the trainer reports after an epoch
// (val_loss, val_main, per sample per pixel), for a checkpoint and any dataset file. Used to
// compare test collections on models trained once (`efference evaluate`).
#include <filesystem>
#include <string>

#include "nn/model.hpp"
#include "train/samples.hpp"

namespace efference::train {

struct SavedModel {
  nn::Model model;
  std::string variant;  // the preset whose layout the weights fit (nn::kVariants)
  int experiment = 0, run = 0, phase = 0, epoch = 0;  // the checkpoint's last completed
};

// Throws InputError naming the file when it holds neither preset's layout.
SavedModel load_saved_model(const std::filesystem::path& checkpoint);

struct TestLosses {
  double val_loss = 0, val_main = 0, main_masked = 0;
  std::int64_t samples = 0;
};

// `test` scaled as the run's was; the sums in fixed chunks in sample order (deterministic).
// main_masked: the share of output pixels above `mask_threshold` (the job's detect.threshold).
TestLosses evaluate_model(nn::Model& model, const SampleSet& test, float mask_threshold);

}  // namespace efference::train
