#pragma once
// `efference analyse`: the paper's statistics from the tidy metrics file that experiment
// runs write (format: analysis/METRICS.md), and its tables (CSV, LaTeX booktabs, a text
// summary in the paper's style) under DIR/tables/.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/metrics.hpp"
#include "stats/stats.hpp"

namespace efference::report {

// The rows analyse reads: metrics/metrics.hpp (read_csv, read_csvs).
using metrics::DeadRun;
using metrics::MetricRow;

struct AnalyseOptions {
  double tr = 0.1;  // the paper's df2 values imply 10% trimming
  double alpha = 0.05;
};

// One group's descriptive statistics: the plain mean and SD (denominator n-1) the paper
// reports as M and SD, and the trimmed mean the test compares.
struct GroupStats {
  std::string label;
  std::size_t n = 0;
  double mean = 0, sd = 0, trimmed_mean = 0;
};

// One omnibus test (t1way) and, where it is significant, its post-hoc comparisons (lincon
// with Holm across all pairs).
struct TestBlock {
  // "markers" (minus the raw baseline), "val_main" (a condition's prediction error),
  // "val_loss", or "schedules" (markers minus the raw baseline, with the schedules)
  std::string what;
  std::string experiment;  // "4", or "1,2,3" for a comparison across experiments
  int phase = 0;
  double baseline = 0;  // mean raw marker count (markers and schedules only)
  std::vector<GroupStats> groups;
  bool tested = false;
  std::string skipped;  // why no test, if !tested
  stats::T1wayResult omnibus;
  bool significant = false;
  bool posthoc_done = false;
  std::string posthoc_skipped;
  stats::LinconResult posthoc;
};

struct Analysis {
  AnalyseOptions options;
  std::vector<TestBlock> markers;  // per experiment and phase: MIW, WS0..WS5
  // Per experiment and phase: each condition's val_main (MIW, WS0..WS5), where the rows hold
  // them ([detect] runs, attenuate/condition_masks.hpp).
  std::vector<TestBlock> prediction;
  std::vector<TestBlock> val_loss;  // exps 1,2,3 and exps 6,7
  // Per experiment and phase whose rows hold schedule conditions ([detect] schedules): the
  // markers test (minus the raw baseline) over MIW, WS0..WS5 and the schedules together
  // (what "schedules"), apart from the paper's, whose groups and Holm family stay its own.
  std::vector<TestBlock> schedules;
  std::vector<std::string> notes;  // what was skipped and why
  std::vector<DeadRun> dead_runs;  // only from files that carry main_active rows
};

Analysis analyse(const std::vector<MetricRow>& rows, const AnalyseOptions& opt);

// The groups analyse compares: for markers metrics::attenuated_conditions() (raw is the
// baseline they are measured from); for val_loss one group per experiment, labelled
// val_loss_group(E).
std::string val_loss_group(const std::string& experiment);  // "exp<E>"

// "***" p < .001, "**" p < .01, "*" p < .05, "n.s." otherwise.
std::string significance_mark(double p);
// The paper's style: "p < 0.0001", "p = 0.009", "p = 0.46".
std::string format_p(double p);

std::string summary_text(const Analysis& a);
// Writes DIR/figures/{loss,markers,miw,self_other,active}_exp<E>.png (PNG, atomically): per
// epoch, the means over runs of the losses, the markers per condition, the learned weights,
// err_self and err_other, and main_active (the paper's Figs. 3, 4, 7 and 9). A figure without
// rows is not written.
std::vector<std::filesystem::path> write_figures(const std::vector<MetricRow>& rows,
                                                 const std::filesystem::path& dir);

// Writes DIR/tables/*.csv, *.tex and summary.txt atomically; returns the files written.
std::vector<std::filesystem::path> write_tables(const Analysis& a,
                                                const std::filesystem::path& dir);

}  // namespace efference::report
