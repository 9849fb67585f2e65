#pragma once
// The generation pipeline: episodes run on OpenMP threads, finished blocks are appended to
// the dataset strictly in episode order through a bounded reorder buffer, so the file is
// byte-identical for any thread count.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "generate/episode.hpp"
#include "generate/scenario.hpp"

namespace efference::generate {

struct RunOptions {
  int threads = 1;
  bool quiet = false;  // no progress output
  // Episodes running or finished but not yet written, at most: memory is about this many
  // episodes of samples (about 42 MB per 500 samples at 320x240). 0 = threads + 1.
  int reorder_capacity = 0;
};

struct RunResult {
  StageTimes stages;  // per stage, summed over threads
  double wall_s = 0;
  std::int64_t samples = 0;
  std::uint64_t ode_messages = 0;  // ODE's non-fatal solver messages during this run
  std::string first_ode_message;
};

// Writes the dataset to `out` (temporary name, renamed when complete). The output directory
// is checked for writability before any episode runs.
// Refuses (IoError naming the folder, before any work) to write the files `jobs[i]` into
// `outs[i]` when their least size together (data::min_file_bytes) exceeds the free space of
// the folder they go to (all in one folder, as --data keeps them).
void check_disk_space(const std::vector<const Scenario*>& jobs,
                      const std::vector<std::filesystem::path>& outs);

RunResult generate_dataset(const Scenario& job, const std::filesystem::path& out,
                           const RunOptions& options);

// The scenario name recorded in the file ("DS1", ...).
std::string scenario_name(const Scenario& job);

}  // namespace efference::generate
