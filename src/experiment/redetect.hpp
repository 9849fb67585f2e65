#pragma once
// `efference detect`: a finished job's detection recounted from its saved models under new
// [detect] settings, without training. Each run's weights after every epoch (when the job ran
// with --keep-epochs; else its checkpoint's, the last epoch) are evaluated on each test set of
// the job and attenuated and detected as the run's end-of-epoch hook did, and the same
// metrics.csv rows are written: the trainer's (train_loss as recorded; the threshold
// binarises main_masked, flow_iou and arm_iou), then markers per condition and each
// attenuated condition's main_masked, flow_iou, arm_iou and val_main. With every epoch kept,
// metrics.csv is the bytes of training the job again with the new settings; with the job's
// own settings, the bytes of its own rows.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "metrics/metrics.hpp"

namespace efference::experiment {

struct RedetectOptions {
  std::filesystem::path job_dir;       // an `efference run` output: job.toml, exp<E>/run<RR>/
  std::filesystem::path out;           // written as a whole: metrics.csv, job.toml
  std::vector<std::string> overrides;  // KEY=VALUE, keys of [detect] only
  // For a job.toml without "# as run" lines only (older records): where the datasets are,
  // and the run's --samples and --reps.
  std::filesystem::path data_dir = "data";
  std::optional<std::int64_t> samples;
  std::optional<int> reps;
  // Refuse a run without every epoch's weights (RunOptions::keep_epochs) instead of
  // recounting its last epoch only.
  bool every_epoch = false;
  bool quiet = false;
};

struct RedetectResult {
  int runs = 0, test_sets = 0, epochs = 0;  // epochs recounted per run
  std::string config_hash;                  // of the configuration recounted
  std::vector<metrics::MetricRow> rows;     // in run order, then the test sets' order
};

// UsageError for an override outside [detect]; InputError naming the file for a folder that
// holds no finished job (no job.toml, no "as run" lines, a missing checkpoint or dataset).
RedetectResult redetect(const RedetectOptions& o);

}  // namespace efference::experiment
