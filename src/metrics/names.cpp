#include <algorithm>
#include <cstdlib>
#include <map>
#include <tuple>

#include "metrics/metrics.hpp"

namespace efference::metrics {

std::string header() {
  std::string h;
  for (const char* c : kColumns) h += std::string(h.empty() ? "" : ",") + c;
  return h;
}

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> m = {
      "train_loss",     "val_loss",        "markers",       "val_main",
      "val_aux_visual", "val_aux_proprio", "val_aux_motor", "miw_visual",
      "miw_proprio",    "miw_motor",       "main_active",   "main_masked",
      "flow_iou",       "err_self",        "err_other",     "arm_iou"};
  return m;
}

const std::vector<std::string>& condition_mask_metrics() {
  static const std::vector<std::string> m = {"main_masked", "flow_iou", "arm_iou", "val_main"};
  return m;
}

const std::vector<std::string>& condition_names() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> v = {"raw", "MIW"};
    for (int k = 0; k < kWeightSets; ++k) v.push_back("WS" + std::to_string(k));
    return v;
  }();
  return c;
}

const std::vector<std::string>& attenuated_conditions() {
  static const std::vector<std::string> c(condition_names().begin() + 1, condition_names().end());
  return c;
}

const std::vector<std::string>& soft_condition_names() {
  static const std::vector<std::string> c = {kSoftPoisson, kSoftWeighted};
  return c;
}

std::optional<ScheduleName> parse_schedule_name(std::string_view name) {
  // KIND_WSa_WSb, one digit each: the sets are WS0..WS<kWeightSets - 1>.
  const auto set = [](std::string_view t) {
    return t.size() == 4 && t[0] == '_' && t[1] == 'W' && t[2] == 'S' && t[3] >= '0' &&
                   t[3] < '0' + kWeightSets
               ? t[3] - '0'
               : -1;
  };
  for (const char* kind : {kRamp, kSwitch}) {
    const std::string_view k(kind);
    if (name.size() != k.size() + 8 || name.substr(0, k.size()) != k) continue;
    const int a = set(name.substr(k.size(), 4)), b = set(name.substr(k.size() + 4, 4));
    if (a < 0 || b < 0 || a == b) return std::nullopt;
    return ScheduleName{std::string(k), a, b};
  }
  return std::nullopt;
}

std::string schedule_name(const ScheduleName& s) {
  std::string n = s.kind;
  for (int k : {s.first, s.second}) n += "_WS" + std::to_string(k);
  return n;
}

bool known_condition(std::string_view name) {
  const auto in = [&](const std::vector<std::string>& v) {
    return std::find(v.begin(), v.end(), name) != v.end();
  };
  return in(condition_names()) || in(soft_condition_names()) || parse_schedule_name(name);
}

bool experiment_less(const std::string& a, const std::string& b) {
  char* ea = nullptr;
  char* eb = nullptr;
  const long na = std::strtol(a.c_str(), &ea, 10), nb = std::strtol(b.c_str(), &eb, 10);
  if (*ea == '\0' && *eb == '\0' && na != nb) return na < nb;
  return a < b;
}

std::vector<DeadRun> dead_runs(std::span<const MetricRow> rows) {
  // main_active per (experiment, phase, run): epoch -> value.
  std::map<std::tuple<std::string, int, int>, std::map<int, double>> active;
  for (const MetricRow& r : rows)
    if (r.metric == "main_active") active[{r.experiment, r.phase, r.run}][r.epoch] = r.value;
  std::vector<DeadRun> dead;
  for (const auto& [k, by_epoch] : active) {
    if (by_epoch.rbegin()->second > 0) continue;
    DeadRun d{std::get<0>(k), std::get<1>(k), std::get<2>(k), 0, static_cast<int>(by_epoch.size())};
    for (const auto& [e, v] : by_epoch) d.dead_epochs += v <= 0;
    dead.push_back(d);
  }
  std::stable_sort(dead.begin(), dead.end(), [](const DeadRun& x, const DeadRun& y) {
    if (x.experiment != y.experiment) return experiment_less(x.experiment, y.experiment);
    return std::pair(x.phase, x.run) < std::pair(y.phase, y.run);
  });
  return dead;
}

double last_value(std::span<const MetricRow> rows, std::string_view metric, double fallback) {
  for (auto it = rows.rbegin(); it != rows.rend(); ++it)
    if (it->metric == metric) return it->value;
  return fallback;
}

}  // namespace efference::metrics
