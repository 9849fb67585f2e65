#pragma once
// `efference run` on a job with a [sweep] table (experiment/sweep.hpp): every variant under
// OUT/<variant>/, in the sweep's order.
//   trained variant         `efference run` of its configuration into OUT/<variant>/, keeping
//                           every epoch's weights when a detection-only variant recounts it;
//   detection-only variant  `efference detect OUT/<parent>` with its [detect] settings into
//                           OUT/<variant>/ (metrics.csv, job.toml), then the statistics.
// OUT/sweep.csv lists the variants. Datasets are shared through --data (a variant that
// changes none of a dataset's keys uses the same file). --resume continues each trained
// variant's runs and skips a detection-only variant whose OUT/<variant>/job.toml already
// holds its config hash. Stages as for one job: generate (every variant's datasets), train
// (trained variants' runs; --variant and --runs pick one array task's), analyse (the merge
// and statistics of trained variants, then the detection-only ones).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "experiment/runner.hpp"
#include "experiment/sweep.hpp"

namespace efference::experiment {

struct SweepRunOptions {
  std::filesystem::path job_file;
  std::vector<std::string> overrides;  // the command line's --set, before each variant's
  std::filesystem::path data_dir = "data";
  std::optional<std::int64_t> samples, test_samples;
  std::string variant;  // one variant's name (an array task); empty: every variant
  RunOptions run;       // out is the sweep's OUT
};

struct SweepSummary {
  Sweep sweep;
  int trained = 0, recounted = 0, skipped = 0;  // variants this call trained, recounted, kept
};

// The ETA of a sweep's variants left: each kind at the mean wall time of those of its kind
// this call made (a training, a recount); "ETA ?" while a kind left has none timed yet.
class SweepPace {
 public:
  void add(bool recount, double seconds) { (recount ? recount_ : train_).push_back(seconds); }
  std::string eta(int trainings_left, int recounts_left) const;

 private:
  std::vector<double> train_, recount_;
};

// The sweep's variants with their hashes (no output written): `efference run --list-variants`.
Sweep plan_sweep(const SweepRunOptions& o);

SweepSummary run_sweep(const SweepRunOptions& o);

}  // namespace efference::experiment
