#pragma once
// The tidy per-epoch metrics file every run writes and analyse reads (analysis/METRICS.md):
//   experiment,phase,run,epoch,condition,metric,value
// Phases, runs and epochs count from 0. One home for its rows, its header, the metric and
// condition names, and what makes a run dead; below train, attenuate and report.
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace efference::metrics {

struct MetricRow {
  std::string experiment;  // "1".."7" in the paper's numbering
  int phase = 0, run = 0, epoch = 0;
  std::string condition = "-";  // raw, MIW, WS0..WS5, soft_*, schedules; "-" otherwise
  std::string metric;
  double value = 0;
};

// The columns, in order, and the header line they make.
inline constexpr const char* kColumns[] = {"experiment", "phase",  "run",  "epoch",
                                           "condition",  "metric", "value"};
std::string header();

// The metrics the trainer and the detector write; a misspelt name would otherwise be read and
// silently left out of every test.
const std::vector<std::string>& metric_names();
// The metrics a row may carry for one attenuated condition (its own mask and prediction
// error, attenuate/condition_masks.hpp) as well as for the trainer (condition "-"):
// main_masked, flow_iou, arm_iou, val_main.
const std::vector<std::string>& condition_mask_metrics();
// The paper's conditions (sec. III, Table II): raw, then the attenuated MIW, WS0..WS5.
inline constexpr int kWeightSets = 6;
const std::vector<std::string>& condition_names();
const std::vector<std::string>& attenuated_conditions();  // condition_names() without raw
inline constexpr const char* kNoCondition = "-";
// The soft attenuations (`[detect] soft = true`), beside the paper's conditions:
// read and plotted, but not in the paper's tests, which stay over MIW and WS0..WS5.
inline constexpr const char* kSoftPoisson = "soft_poisson";
inline constexpr const char* kSoftWeighted = "soft_weighted";
const std::vector<std::string>& soft_condition_names();
// The time-varying weightings (`[detect] schedules`, attenuate/conditions.hpp) between two of
// the fixed sets WSa and WSb, a != b: "ramp_WSa_WSb" and "switch_WSa_WSb". Read, plotted,
// and tested beside the paper's conditions (report::Analysis::schedules), not in them.
inline constexpr const char* kRamp = "ramp";
inline constexpr const char* kSwitch = "switch";
struct ScheduleName {
  std::string kind;  // kRamp or kSwitch
  int first = 0, second = 0;
};
// The parts of a schedule name; nullopt for any other text.
std::optional<ScheduleName> parse_schedule_name(std::string_view name);
std::string schedule_name(const ScheduleName& s);  // its inverse
// Whether `name` is a condition a markers row may carry: condition_names(), the soft ones or
// a schedule.
bool known_condition(std::string_view name);

// Numeric experiment ids sort as numbers ("10" after "9"), others as text after them.
bool experiment_less(const std::string& a, const std::string& b);

// Header line plus one line per row; values with 9 significant digits.
std::string format_csv(std::span<const MetricRow> rows);
void write_csv(const std::filesystem::path& path, std::span<const MetricRow> rows);

// Throws InputError naming the file, line and field (header, unknown metric or condition,
// non-integer phase/run/epoch, non-finite value, duplicate key).
std::vector<MetricRow> parse_csv(std::string_view text, const std::string& name);
std::vector<MetricRow> read_csv(const std::filesystem::path& path);
// Several files analysed together (e.g. every experiment's OUT/metrics.csv), rows in file
// order. Throws InputError naming both files when one key appears in two of them.
std::vector<MetricRow> read_csvs(const std::vector<std::filesystem::path>& paths);

// A run whose main output predicted no flow anywhere on the test set at the end of a phase
// (`main_active` 0 in its last epoch): its output ReLU is dead, its losses are the zero
// predictor's and its attenuation masks nothing (docs/model.md, "Learning on DS1").
struct DeadRun {
  std::string experiment;
  int phase = 0, run = 0;
  int dead_epochs = 0, epochs = 0;  // epochs of the phase with main_active 0, of all
};
// Sorted by experiment, phase, run; only rows `main_active` count.
std::vector<DeadRun> dead_runs(std::span<const MetricRow> rows);

// The value of `metric` in the last row that has it, or `fallback`.
double last_value(std::span<const MetricRow> rows, std::string_view metric, double fallback);

}  // namespace efference::metrics
