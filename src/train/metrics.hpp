#pragma once
// Per-epoch metrics of a run as tidy rows (analysis/METRICS.md):
//   experiment,phase,run,epoch,condition,metric,value
// Phases, runs and epochs count from 0; the trainer's rows carry condition "-".
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace efference::train {

struct MetricRow {
  int experiment = 0, phase = 0, run = 0, epoch = 0;
  std::string condition = "-";
  std::string metric;
  double value = 0;
};

inline constexpr const char* kMetricsHeader = "experiment,phase,run,epoch,condition,metric,value";

// Header line plus one line per row; values with 9 significant digits.
std::string format_metrics_csv(std::span<const MetricRow> rows);
void write_metrics_csv(const std::filesystem::path& path, std::span<const MetricRow> rows);

}  // namespace efference::train
