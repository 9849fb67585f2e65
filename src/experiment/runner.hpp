#pragma once
// `efference run`: one experiment job end to end.
//   1. datasets: each one's file is generated when missing, reused when present (its stored
//      configuration hash must match);
//   2. training: every run, with attenuation and detection after every epoch when the job
//      has a [detect] table (train::run_job, checkpoints, --resume);
//   3. statistics: OUT/metrics.csv analysed into OUT/analysis/tables/ (report::analyse).
// Everything is written to temporary names and renamed; a killed job is continued with
// --resume and ends with the same bytes as an uninterrupted one.
#include <filesystem>

#include "experiment/job.hpp"

namespace efference::experiment {

struct RunOptions {
  std::filesystem::path out;
  int threads = 1;
  int reps = 0;  // 0: the job's [run] reps
  bool resume = false, quiet = false;
};

struct RunSummary {
  int generated = 0, reused = 0;  // datasets
  int reps = 0;
  std::filesystem::path metrics, tables;
};

RunSummary run_experiment(const ExperimentJob& job, const RunOptions& options);

}  // namespace efference::experiment
