#pragma once
// `efference compare` on a sweep's output (experiment/sweep.hpp): the paper's findings for
// each variant, side by side. DIR is one sweep (DIR/sweep.csv, DIR/<variant>/metrics.csv) or
// a folder of sweeps that share their variants' names (DIR/<job>/sweep.csv,
// DIR/<job>/<variant>/metrics.csv: the variant's rows are those of every job). Writes
//   OUT/robustness.md, .tex   one row per finding, one verdict column per variant, under the
//                             tally of each variant;
//   OUT/robustness.csv        tidy: variant,settings,kind,where,test,item,verdict,effect;
//   OUT/figures/robustness.{pdf,svg,png}   (analysis/robustness.py) the verdicts' tally and
//                             each MIW-vs-WS pair's effect against the swept value.
// OUT is replaced as a whole.
#include <filesystem>
#include <string>
#include <vector>

#include "report/compare.hpp"
#include "report/findings.hpp"

namespace efference::report {

struct SweepVariantFindings {
  std::string name, settings;
  std::vector<std::filesystem::path> inputs;  // its metrics files
  Findings findings;
};

struct SweepCompareOutcome {
  std::vector<SweepVariantFindings> variants;
  std::string figures_note;
  std::vector<std::filesystem::path> written;
};

// Whether DIR holds a sweep (DIR/sweep.csv) or sweeps one level down.
bool is_sweep_output(const std::filesystem::path& dir);

SweepCompareOutcome compare_sweep(const std::filesystem::path& dir,
                                  const std::filesystem::path& paper,
                                  const std::filesystem::path& out, const CompareOptions& opt);

std::string robustness_markdown(const std::vector<SweepVariantFindings>& v);
std::string robustness_csv(const std::vector<SweepVariantFindings>& v);
std::string robustness_latex(const std::vector<SweepVariantFindings>& v);

}  // namespace efference::report
