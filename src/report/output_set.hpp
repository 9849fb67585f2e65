#pragma once
// The whole output of an analysis, or nothing: tables and figures are written into a
// staging directory beside them and moved into place only when all are complete, so a
// failing analysis leaves the previous tables and figures as they were, never a mix.
#include <filesystem>
#include <vector>

#include "report/report.hpp"

namespace efference::report {

struct WrittenSet {
  std::vector<std::filesystem::path> tables, figures;  // their final paths
};

// DIR/tables/ and DIR/figures/ as write_tables and write_figures make them.
WrittenSet write_analysis(const Analysis& a, const std::vector<MetricRow>& rows,
                          const std::filesystem::path& dir);

}  // namespace efference::report
