#pragma once
// Helpers shared by the trainer's loop and run tests.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "metrics/metrics.hpp"

namespace efference::train::testing {

inline std::filesystem::path temp_dir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  (prefix + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The value of metric `name` at (phase, epoch); a test failure if there is none.
inline double value(const std::vector<MetricRow>& rows, int phase, int epoch,
                    const std::string& name) {
  for (const auto& r : rows)
    if (r.phase == phase && r.epoch == epoch && r.metric == name) return r.value;
  ADD_FAILURE() << "no " << name;
  return 0;
}

}  // namespace efference::train::testing
