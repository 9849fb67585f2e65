#pragma once
// `efference compare`: the paper's published numbers (analysis/paper.toml) beside a
// reproduction's, one row per printed number, with whether the paper's finding holds in the
// reproduction and whether the printed number agrees with the paper's own other numbers.
// Our numbers are those of `efference analyse` on the reproduction's metrics (the same
// tests, options and library code), never recomputed another way.
#include <filesystem>
#include <string>
#include <vector>

#include "report/findings.hpp"
#include "report/paper_numbers.hpp"
#include "report/report.hpp"

namespace efference::report {

struct SideBySideRow {
  std::string where;  // in the paper
  std::string what;   // markers, val_loss
  std::string experiment;
  int phase = 0;
  bool phased = false;   // the experiment has several phases (exps 4 and 5)
  std::string item;      // "omnibus", a group ("MIW"), a pair ("MIW vs WS5")
  std::string quantity;  // F, df1, df2, p, claim, M, SD, mark
  std::string paper;     // as printed
  std::string ours;      // at the paper's precision; "-" when we have no such number
  // yes/no: the reproduction has the paper's significance at alpha and, where the paper
  // states a significant direction, the same direction; "-" for a number that is no finding
  // (df, SD) or when the reproduction lacks it.
  std::string holds;
  std::string consistent;  // yes/no: agrees with the paper's own numbers; "-": not checkable
  std::string note;
};

struct SideBySide {
  std::string paper_name;           // the numbers file's name (no directory)
  std::string paper_hash;           // its config hash
  std::vector<std::string> inputs;  // the metrics files, relative to the reproduction dir
  AnalyseOptions options;
  double alpha = 0.05;  // of `holds`
  std::vector<SideBySideRow> rows;
};

// The rows, in the order of the numbers file.
SideBySide compare(const PaperNumbers& paper, const Analysis& ours,
                   const std::vector<std::string>& inputs);

std::string side_by_side_markdown(const SideBySide& s);
std::string side_by_side_csv(const SideBySide& s);
std::string side_by_side_latex(const SideBySide& s);
// The rows whose printed value does not follow from the paper's other numbers.
std::vector<const SideBySideRow*> inconsistent_rows(const SideBySide& s);
struct RowCounts {
  int holds = 0, fails = 0, not_a_finding = 0, inconsistent = 0;  // holds yes, no, -
};
RowCounts count_rows(const SideBySide& s);

// Name order with runs of digits compared as numbers: "exp9" before "exp10".
bool natural_less(const std::string& a, const std::string& b);

// DIR/metrics.csv and DIR/*/metrics.csv (one level down, e.g. DIR/exp1/metrics.csv), in
// name order with numbers as numbers (exp10 after exp9). InputError when there is none.
std::vector<std::filesystem::path> find_metrics_files(const std::filesystem::path& dir);

struct CompareOptions {
  AnalyseOptions analyse;
  bool figures = true;
  // Figs. 5/6 for run 0 of exp. 1 when its checkpoint and DS1 are at hand (find_sequence_run).
  bool sequence = true;
  std::string python = "/usr/bin/python3";  // Debian's, which sees python3-matplotlib
  std::filesystem::path figures_script;     // empty: analysis/figures.py of this source tree
};

struct CompareOutcome {
  SideBySide table;
  Findings findings;
  std::string sequence_note;  // where the Figs. 5/6 frames came from, or why there are none
  std::vector<std::filesystem::path> written;  // under OUT, after the rename
  std::string figures_note;                    // why figures were not drawn, if they were not
};

// Run 0 of exp. 1 as a reproduction keeps it: a job's run directory beside one of DIR's
// metrics files (M/exp1/run00/checkpoint.bin, train::run_dir) and DS1 in DIR/data
// (ds1-<hash>.h5, the first in name order). Empty paths when either is missing.
struct SequenceRun {
  std::filesystem::path checkpoint, data;
};
SequenceRun find_sequence_run(const std::filesystem::path& dir,
                              const std::vector<std::filesystem::path>& metrics);

// Reads DIR's metrics files, analyses them as `efference analyse` does, compares with the
// numbers file and writes OUT/compare.{md,csv,tex}, OUT/findings.{md,csv,tex} and
// OUT/figures/ (analysis/figures.py); with run 0 of exp. 1 at hand, OUT/sequence/ (Figs. 5
// and 6, write_sequences), else the Figs. 5/6 finding reads DIR/sequence/frames.csv if there
// is one; then OUT/report.html, the page of all of it (report_html). All into a temporary
// directory that then replaces OUT in one rename.
CompareOutcome compare_reproduction(const std::filesystem::path& dir,
                                    const std::filesystem::path& paper,
                                    const std::filesystem::path& out, const CompareOptions& opt);

}  // namespace efference::report
