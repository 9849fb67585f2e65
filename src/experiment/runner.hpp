#pragma once
// `efference run`: one experiment job end to end.
//   1. datasets: each one's file is generated when missing, reused when present (its stored
//      configuration hash must match);
//   2. training: every run, with attenuation and detection after every epoch when the job
//      has a [detect] table (train::run_job, checkpoints, --resume);
//   3. statistics: OUT/metrics.csv analysed into OUT/analysis/tables/ (report::analyse).
// Everything is written to temporary names and renamed; a killed job is continued with
// --resume and ends with the same bytes as an uninterrupted one. Beside the metrics,
// OUT/job.toml records the build, its libraries, the config hash and the seed, and every call
// but a generate-only one adds its stages' wall times to OUT/stages.csv (a slice of the runs:
// OUT/stages-runs-A-B.csv; times, so never the same bytes), which `efference compare`'s
// report shows (report/run_record.hpp).
#include <filesystem>
#include <string>

#include "experiment/job.hpp"

namespace efference::experiment {

// A cluster runs the stages apart: generate once, train slices of the runs (array tasks),
// analyse when every run has finished. The result is the same bytes as Stage::All.
enum class Stage { All, Generate, Train, Analyse };
Stage parse_stage(const std::string& s);  // "all" | "generate" | "train" | "analyse"

struct RunOptions {
  std::filesystem::path out;
  int threads = 1;
  int reps = 0;      // 0: the job's [run] reps
  std::string runs;  // "A:B": train runs A..B-1 only (train::parse_run_slice); empty: all
  Stage stage = Stage::All;
  bool resume = false, quiet = false;
  // Every epoch's weights kept beside each run's checkpoint (train::epoch_weights_path), so
  // that `efference detect` recounts every epoch, not only the last.
  bool keep_epochs = false;
};

struct RunSummary {
  int generated = 0, reused = 0;  // datasets
  int reps = 0, trained = 0;      // runs of the job, runs trained by this call
  int epochs = 0;                 // epochs this call trained, over its runs (0: all resumed done)
  bool analysed = false;
  std::filesystem::path metrics, tables;
};

RunSummary run_experiment(const ExperimentJob& job, const RunOptions& options);

}  // namespace efference::experiment
