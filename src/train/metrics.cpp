#include "train/metrics.hpp"

#include <cstdio>

#include "core/atomic_file.hpp"

namespace efference::train {

std::string format_metrics_csv(std::span<const MetricRow> rows) {
  std::string out = std::string(kMetricsHeader) + "\n";
  char buf[64];
  for (const auto& r : rows) {
    out += std::to_string(r.experiment) + "," + std::to_string(r.phase) + "," +
           std::to_string(r.run) + "," + std::to_string(r.epoch) + "," + r.condition + "," +
           r.metric + ",";
    std::snprintf(buf, sizeof buf, "%.9g", r.value);
    out += buf;
    out += '\n';
  }
  return out;
}

void write_metrics_csv(const std::filesystem::path& path, std::span<const MetricRow> rows) {
  write_file_atomic(path, format_metrics_csv(rows));
}

}  // namespace efference::train
