#pragma once
// An experiment job (jobs/exp1.toml .. exp7.toml): the datasets it needs, the training and
// the detection after every epoch.
//
//   [run]
//   reps = 10                        # runs (the paper: 10); --reps overrides
//
//   [[dataset]]                      # one per collection the job uses
//   name = "ds1"                     # how [train] phases and test name it
//   scenario = "datasets/ds1.toml"   # scenario file (relative to the working directory)
//   samples = 25000                  # optional: overrides the scenario's dataset.samples
//   set = ["dataset.seed=2"]         # optional: more overrides of the scenario's keys
//
//   [train]                          # src/train/job.hpp; phases and test entries are
//   phases = ["ds1"]                 # dataset names (or file paths), "ds1,ds3" = both
//   test = "ds1"
//
//   [detect]                         # src/attenuate/detection_stage.hpp (optional)
//
// A dataset is stored as DATA_DIR/<name>-<config hash>.h5: the hash covers the scenario's
// effective configuration, so a file is reused only by a job that asks for the same data,
// and datasets of different sizes live side by side.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "attenuate/detection_stage.hpp"
#include "config/config.hpp"
#include "generate/scenario.hpp"
#include "train/job.hpp"

namespace efference::experiment {

struct DatasetSpec {
  std::string name;
  std::filesystem::path file;  // DATA_DIR/<name>-<hash>.h5
  generate::Scenario job;      // what generating it runs
};

struct ExperimentJob {
  int reps = 10;
  std::vector<DatasetSpec> datasets;
  train::TrainJob train;  // phases and test resolved to the datasets' files
  attenuate::DetectSettings detect;
  std::string canonical, config_hash;  // of the job file with its overrides
};

// The hash of a job's configuration text with its datasets' configuration hashes
// (ExperimentJob::config_hash): --samples changes the data, not the job file.
std::string data_config_hash(const std::string& canonical,
                             const std::vector<DatasetSpec>& datasets);

// `samples` (from --samples) overrides every dataset's size; `test_samples` (--test-samples)
// that of the datasets no training phase uses. Those are generated as their test part alone
// (dataset.test_only), which pairs with a training collection of the same size and
// motion_seed. Errors name the file and line
// (an unknown dataset name in [train], a duplicate name, a bad scenario file or key).
ExperimentJob read_experiment_job(const config::Config& cfg, const std::filesystem::path& data_dir,
                                  std::optional<std::int64_t> samples = std::nullopt,
                                  std::optional<std::int64_t> test_samples = std::nullopt);

}  // namespace efference::experiment
