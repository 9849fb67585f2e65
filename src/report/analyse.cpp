// The paper's analysis: per experiment and phase, marker counts after attenuation minus the
// mean raw baseline, compared across MIW and WS0..WS5 with t1way, and where significant
// with lincon (Holm across all pairs); the same test over each condition's prediction error
// (val_main rows of a condition); validation loss across exps 1-3 and between 6 and 7; and
// where the rows hold schedules, the markers test again with them beside MIW and WS0..WS5.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>

#include "core/error.hpp"
#include "report/report.hpp"

namespace efference::report {
namespace {

using metrics::experiment_less;

GroupStats describe(const stats::Sample& s, double tr) {
  GroupStats g;
  g.label = s.label;
  g.n = s.values.size();
  if (g.n == 0) return g;
  long double sum = 0;
  for (double v : s.values) sum += v;
  g.mean = static_cast<double>(sum / static_cast<long double>(g.n));
  long double ss = 0;
  for (double v : s.values) ss += (v - g.mean) * (v - g.mean);
  g.sd = g.n > 1 ? std::sqrt(static_cast<double>(ss / static_cast<long double>(g.n - 1))) : NAN;
  g.trimmed_mean = stats::trimmed_mean(s.values, tr);
  return g;
}

// t1way, then lincon with Holm when significant; a failed precondition skips the block
// with its reason instead of stopping the whole analysis.
void run_tests(TestBlock& b, const std::vector<stats::Sample>& groups, const AnalyseOptions& o,
               std::vector<std::string>& notes, const std::string& where) {
  for (const auto& s : groups) b.groups.push_back(describe(s, o.tr));
  if (groups.size() < 2) {
    b.skipped = "fewer than 2 groups";
  } else {
    for (const auto& s : groups)
      if (s.values.size() < 2) b.skipped = "group " + s.label + " has fewer than 2 values";
  }
  if (b.skipped.empty()) {
    try {
      b.omnibus = stats::t1way(groups, o.tr);
      b.tested = true;
    } catch (const InputError& e) {
      b.skipped = e.what();
    }
  }
  if (!b.tested) {
    notes.push_back(where + ": no test (" + b.skipped + ")");
    return;
  }
  b.significant = b.omnibus.p_value < o.alpha;
  if (!b.significant) return;
  try {
    b.posthoc =
        stats::lincon(groups, {o.tr, o.alpha, stats::Adjust::holm, stats::CritMethod::wrs2});
    b.posthoc_done = true;
  } catch (const InputError& e) {
    b.posthoc_skipped = e.what();
    notes.push_back(where + ": no post-hoc comparisons (" + b.posthoc_skipped + ")");
  }
}

// The schedules' block of one experiment and phase: `paper` (the paper's groups, markers
// minus the baseline) with each schedule condition's beside them, tested together. Empty
// `what` when the rows hold no schedule.
TestBlock schedule_block(const TestBlock& markers, const std::vector<stats::Sample>& paper,
                         const std::map<std::string, std::vector<double>>& by_cond,
                         const AnalyseOptions& o, std::vector<std::string>& notes,
                         const std::string& where) {
  std::vector<stats::Sample> groups = paper;
  for (const auto& [c, v] : by_cond) {
    if (!metrics::parse_schedule_name(c)) continue;
    stats::Sample g{c, {}};
    for (double x : v) g.values.push_back(x - markers.baseline);
    groups.push_back(std::move(g));
  }
  TestBlock b;
  if (groups.size() == paper.size()) return b;
  b.what = "schedules";
  b.experiment = markers.experiment;
  b.phase = markers.phase;
  b.baseline = markers.baseline;
  run_tests(b, groups, o, notes, where + " with the schedules");
  return b;
}

}  // namespace

std::string val_loss_group(const std::string& experiment) { return "exp" + experiment; }

std::string significance_mark(double p) {
  if (p < 0.001) return "***";
  if (p < 0.01) return "**";
  if (p < 0.05) return "*";
  return "n.s.";
}

std::string format_p(double p) {
  if (p < 0.0001) return "p < 0.0001";
  char b[32];
  std::snprintf(b, sizeof b, p >= 0.9995 ? "%.1f" : "%.2g", p);
  return std::string("p = ") + b;
}

Analysis analyse(const std::vector<MetricRow>& rows, const AnalyseOptions& opt) {
  Analysis a;
  a.options = opt;
  // markers: (experiment, phase) -> condition -> (run, epoch) -> value.
  using Key = std::pair<std::string, int>;
  auto key_less = [](const Key& x, const Key& y) {
    if (x.first != y.first) return experiment_less(x.first, y.first);
    return x.second < y.second;
  };
  std::map<Key, std::map<std::string, std::vector<double>>, decltype(key_less)> markers(key_less);
  std::map<Key, std::map<std::string, std::vector<double>>, decltype(key_less)> errors(key_less);
  std::map<std::string, std::vector<double>, decltype(&experiment_less)> val(&experiment_less);
  for (const MetricRow& r : rows) {
    if (r.metric == "markers") markers[{r.experiment, r.phase}][r.condition].push_back(r.value);
    if (r.metric == "val_main" && r.condition != metrics::kNoCondition)
      errors[{r.experiment, r.phase}][r.condition].push_back(r.value);
    if (r.metric == "val_loss") val[r.experiment].push_back(r.value);
  }
  a.dead_runs = metrics::dead_runs(rows);
  const std::vector<std::string>& conds = metrics::attenuated_conditions();
  for (const auto& [key, by_cond] : markers) {
    TestBlock b;
    b.what = "markers";
    b.experiment = key.first;
    b.phase = key.second;
    const std::string where =
        "exp " + key.first + " phase " + std::to_string(key.second) + " markers";
    auto raw = by_cond.find("raw");
    if (raw == by_cond.end()) {
      b.skipped = "no raw baseline rows";
      a.notes.push_back(where + ": no test (" + b.skipped + ")");
      a.markers.push_back(std::move(b));
      continue;
    }
    long double s = 0;
    for (double v : raw->second) s += v;
    b.baseline = static_cast<double>(s / static_cast<long double>(raw->second.size()));
    std::vector<stats::Sample> groups;
    for (const std::string& c : conds) {
      auto it = by_cond.find(c);
      if (it == by_cond.end()) continue;
      stats::Sample g{c, {}};
      for (double v : it->second) g.values.push_back(v - b.baseline);
      groups.push_back(std::move(g));
    }
    for (const auto& [c, v] : by_cond)
      if (c != "raw" && std::find(conds.begin(), conds.end(), c) == conds.end())
        a.notes.push_back(
            where + ": condition " + c + " is not one of MIW, WS0..WS" +
            std::to_string(metrics::kWeightSets - 1) +
            (metrics::parse_schedule_name(c)
                 ? "; not in the paper's test (tested with them in the schedules' test)"
             : metrics::known_condition(c)
                 ? "; not in the paper's test (shown in the markers figure)"
                 : "; ignored"));
    run_tests(b, groups, opt, a.notes, where);
    TestBlock sched = schedule_block(b, groups, by_cond, opt, a.notes, where);
    a.markers.push_back(std::move(b));
    if (!sched.what.empty()) a.schedules.push_back(std::move(sched));
  }
  for (const auto& [key, by_cond] : errors) {
    TestBlock b;
    b.what = "val_main";
    b.experiment = key.first;
    b.phase = key.second;
    std::vector<stats::Sample> groups;
    for (const std::string& c : conds)
      if (auto it = by_cond.find(c); it != by_cond.end()) groups.push_back({c, it->second});
    run_tests(b, groups, opt, a.notes,
              "exp " + key.first + " phase " + std::to_string(key.second) + " val_main");
    a.prediction.push_back(std::move(b));
  }
  for (const std::vector<std::string>& set :
       {std::vector<std::string>{"1", "2", "3"}, std::vector<std::string>{"6", "7"}}) {
    TestBlock b;
    b.what = "val_loss";
    std::vector<stats::Sample> groups;
    for (const std::string& e : set) {
      auto it = val.find(e);
      if (it == val.end()) continue;
      b.experiment += (b.experiment.empty() ? "" : ",") + e;
      groups.push_back({val_loss_group(e), it->second});
    }
    const std::string want = set.size() == 3 ? "1,2,3" : "6,7";
    if (groups.empty()) {
      a.notes.push_back("val_loss of exps " + want + ": no rows; not tested");
      continue;
    }
    run_tests(b, groups, opt, a.notes, "val_loss of exps " + want);
    a.val_loss.push_back(std::move(b));
  }
  return a;
}

}  // namespace efference::report
