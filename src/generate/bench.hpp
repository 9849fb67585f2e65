#pragma once
// `efference bench generate`: the generation pipeline timed per stage, on scenario files
// written to a temporary file that is deleted.
#include <filesystem>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "generate/episode.hpp"

namespace efference::generate {

// The paper's three scenario files of the source tree (datasets/ds1.toml, ds2, ds3): the
// default mix of `bench generate`.
std::vector<std::filesystem::path> paper_scenarios();

struct BenchResult {
  std::string scenarios;  // comma-separated scenario names
  StageTimes stages;      // summed over scenarios and threads
  double wall_s = 0;
};

BenchResult bench_generate(const std::vector<config::Config>& scenarios, int threads);

}  // namespace efference::generate
