#pragma once
// A training job: the [train] table of a job file and the repetitions it runs.
//
//   [train]
//   experiment = 1
//   seed = 1                       # job seed; run seed = derive_seed(seed, "run", {exp, rep})
//   phases = ["data/ds1.h5"]       # one entry per phase; "a.h5,b.h5" = both collections
//   test = "data/ds1.h5"           # its last 5% is the test (and validation) set
//   epochs = 10                    # per phase
//   replay = 0.0                   # rehearsal, [0, 1): share of each epoch from earlier
//                                  # phases' sets (below); 0 = off
//   batch = 32
//   lr = 1e-3                      # also beta1, beta2, eps (Keras defaults)
//   variant = "paper"              # "paper" | "as-coded": preset of the options below
//   aux_decoder = "shared"         # "shared" | "separate"
//   regulariser = "paper"          # "paper" | "as-coded" | "none"
//   aux_weight_gradient = true
//   custom_fusion_pass = false
//   output = "relu"                # "relu" | "leaky": the decoders' last activation in
//                                  # training (prediction always clips at 0)
//   output_slope = 0.01            # leaky: slope below zero, (0, 1]
//   output_init = 1.0              # gain on the Glorot limit of the decoders' last kernel
//   scaling = "limits"             # "limits" | "as-coded" (default follows variant)
//
//   [[train.also_test]]            # optional, any number, after the keys above: the same
//   experiment = 5                 # runs are also tested on this set after every epoch, and
//   test = "data/ds3.h5"           # its rows are this experiment's (jobs/exp4+5.toml)
//
// Paths are taken relative to the working directory.
//
// replay = F: from the second phase on, floor(F * N) of an epoch's N samples (N: the size
// of the phase's training set) are drawn uniformly, with replacement, from the pooled
// training sets of the earlier phases, each set once and the phase's own set left out; they
// take the places of the last floor(F * N) samples of the epoch's shuffle, and the N are
// shuffled together. An epoch keeps its N samples and its steps, so a run with replay costs
// what one without does. The draws derive from (run seed, phase, epoch), like the shuffle:
// the checkpoint needs nothing new and a resumed run draws the same samples. A phase whose
// earlier phases all trained on its own set replays nothing; a job in which no phase has
// anything to replay (a single phase) refuses replay > 0 (docs/model.md, "Replay across
// phases").
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "config/config.hpp"
#include "train/trainer.hpp"

namespace efference::train {

// Another experiment that is this training tested on another set: exps. 4 and 5 (and 6 and 7)
// of Table I train the same way and differ only in their test set.
struct AlsoTest {
  int experiment = 0;
  std::filesystem::path test;
};

struct TrainJob {
  int experiment = 1;
  std::uint64_t seed = 1;
  std::vector<std::vector<std::filesystem::path>> phases;
  std::filesystem::path test;
  std::vector<AlsoTest> also_tests;
  int epochs = 10, batch = 32;
  double replay = 0;  // see the table above
  AdamOptions adam;
  std::string variant = "paper";
  nn::ModelOptions model;
  Scaling scaling = Scaling::Limits;
  std::string config_hash;  // of the whole effective job configuration
};

// Reads the [train] table (marks its keys on `cfg`; the caller runs cfg.finish()).
TrainJob read_train_job(const config::Config& cfg);

std::uint64_t run_seed(const TrainJob& job, int rep);
// Where run `rep` keeps its checkpoint and metrics: OUT/exp<E>/run<RR>.
std::filesystem::path run_dir(const std::filesystem::path& out, int experiment, int rep);
RunSpec run_spec(const TrainJob& job, int rep, const std::filesystem::path& out);

struct JobOptions {
  int reps = 1;
  // Runs first_rep..last_rep-1 only (a slice, e.g. one SLURM array task); last_rep -1 = reps.
  // A slice writes its runs' directories but not OUT/metrics.csv: collect_metrics() merges
  // the finished runs afterwards, into the same bytes a whole job writes.
  int first_rep = 0, last_rep = -1;
  int threads = 1;  // cores to use
  std::filesystem::path out;
  bool resume = false, quiet = false;
  // What `on_epoch` (detection) is worth on the progress line, in training samples per epoch
  // of a run: a first guess, each run measures the real split (RunSpec::hook_progress).
  std::uint64_t hook_progress = 0;
  // The [detect] threshold, for every run's main_masked, flow_iou and arm_iou rows.
  float mask_threshold = nn::kReferenceMaskThreshold;
  bool keep_epochs = false;  // RunSpec::keep_epochs for every run
  // Called once the datasets are loaded and their values checked, before any run writes into
  // `out`: where the caller records the job's configuration (a refused dataset leaves the
  // record of the earlier job).
  std::function<void()> on_data_checked;
};

// Runs reps 0..reps-1: one run per core in an outer OpenMP loop when reps >= threads (each
// model single-threaded), else one after another with data-parallel train steps. The
// model's train step is bitwise thread-count independent, so both give the same bytes.
// Writes OUT/metrics.csv (every run's rows, in rep order). `on_epoch` (optional) must be
// thread-safe when runs go in parallel.
std::vector<RunResult> run_job(const TrainJob& job, const JobOptions& opts,
                               const std::function<void(int rep, EpochEnd&)>& on_epoch = {});

// Every row of runs 0..reps-1 from their checkpoints, in rep order: what run_job writes to
// OUT/metrics.csv. Throws InputError naming the run whose checkpoint is missing, belongs to
// another configuration, or has not finished its last epoch.
std::vector<MetricRow> collect_metrics(const TrainJob& job, const std::filesystem::path& out,
                                       int reps);

// "A:B" (runs A..B-1) or "A" (run A alone), checked against reps; for --runs.
std::pair<int, int> parse_run_slice(const std::string& text, int reps);

}  // namespace efference::train
