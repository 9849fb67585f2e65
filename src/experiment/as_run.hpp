#pragma once
// The lines `efference run` adds to a job's job.toml after its configuration: the runs and
// the datasets as used (the files, their sizes), comments to TOML. `efference detect` reads
// them back to find a finished job's test sets.
//
//   # as run: reps = 2 (--reps 2)
//   # as run: dataset ds1 = out/data/ds1-4acf728926f478c6.h5, 16000 samples
//   # as run: dataset ds3 = out/data/ds3-f81f92d367d07dbf.h5, 16000 samples (its test part stored)
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "experiment/job.hpp"

namespace efference::experiment {

struct AsRunDataset {
  std::string name;
  std::filesystem::path file;
  std::int64_t samples = 0;
  bool test_only = false;
};

struct AsRun {
  int reps = 0;
  std::optional<int> reps_flag;  // --reps, when it set them
  std::vector<AsRunDataset> datasets;
};

// A job's datasets as this call uses them (their files and sizes), with its runs.
AsRun as_run_of(const std::vector<DatasetSpec>& datasets, int reps,
                std::optional<int> reps_flag = std::nullopt);
std::string as_run_text(const AsRun& a);
// Empty when the file has no "as run" lines (a record written before they existed, or of a
// job whose training never started); InputError naming the file and line for a malformed one.
std::optional<AsRun> read_as_run(const std::filesystem::path& job_toml);

}  // namespace efference::experiment
