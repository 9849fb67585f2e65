#pragma once
// The training stage that `efference train` and `efference run` share: the checks before
// any run starts, the provenance file, detection after every epoch, and how the runs ended.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "attenuate/detection_stage.hpp"
#include "train/job.hpp"

namespace efference::experiment {

// What OUT/job.toml and OUT/train_config.toml hold: the build, its libraries, the
// configuration hash, the job's seed and the effective configuration
// (report::job_record_text).
std::string provenance(const std::string& config_hash, std::uint64_t seed,
                       const std::string& canonical);

// Checks the datasets and, with --resume, the checkpoints (train::preflight), and loads the
// datasets with the reader's checks of their values; only then writes `provenance_text` to
// `provenance_file`, so a refused command leaves the earlier one's record. Then trains the runs of
// `opts`, counting markers after every epoch when `detect` asks for it.
std::vector<train::RunResult> train_stage(const train::TrainJob& job,
                                          const attenuate::DetectSettings& detect,
                                          train::JobOptions opts,
                                          const std::filesystem::path& provenance_file,
                                          const std::string& provenance_text);

// One line a run (final val_loss, share of pixels active, dead or not) and a note counting
// the runs that end with a dead output (metrics::dead_runs).
void print_run_summary(const std::vector<train::RunResult>& results, const train::TrainJob& job,
                       const train::JobOptions& opts);

}  // namespace efference::experiment
