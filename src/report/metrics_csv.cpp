// The tidy metrics file (analysis/METRICS.md): experiment,phase,run,epoch,condition,metric,value.
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <tuple>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "report/report.hpp"

namespace efference::report {
namespace {

const char* const kColumns[] = {"experiment", "phase",  "run",  "epoch",
                                "condition",  "metric", "value"};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> f;
  std::size_t start = 0;
  for (;;) {
    const std::size_t c = line.find(',', start);
    f.push_back(trim(line.substr(start, c == std::string_view::npos ? c : c - start)));
    if (c == std::string_view::npos) return f;
    start = c + 1;
  }
}

const char* const kMetrics[] = {"train_loss",     "val_loss",        "markers",       "val_main",
                                "val_aux_visual", "val_aux_proprio", "val_aux_motor", "miw_visual",
                                "miw_proprio",    "miw_motor",       "main_active",   "main_masked",
                                "flow_iou"};

bool known_metric(std::string_view m) {
  for (const char* k : kMetrics)
    if (m == k) return true;
  return false;
}

std::string known_metrics() {
  std::string s;
  for (const char* k : kMetrics) s += std::string(s.empty() ? "" : ", ") + k;
  return s;
}

bool valid_condition(std::string_view c) {
  if (c == "raw" || c == "MIW" || c == "-") return true;
  // Table II has the weight sets WS0..WS5; anything else is a typo analyse would not test.
  return c.size() == 3 && c.substr(0, 2) == "WS" && c[2] >= '0' && c[2] <= '5';
}

}  // namespace

std::vector<MetricRow> parse_metrics_csv(std::string_view text, const std::string& name) {
  std::vector<MetricRow> rows;
  std::set<std::tuple<std::string, int, int, int, std::string, std::string>> seen;
  std::size_t line_no = 0, pos = 0;
  bool header = false;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    auto fail = [&](const std::string& what) {
      throw InputError(name + ":" + std::to_string(line_no) + ": " + what);
    };
    if (line.empty()) continue;
    const std::vector<std::string_view> f = split(line);
    if (!header) {
      std::string want;
      for (const char* c : kColumns) want += std::string(want.empty() ? "" : ",") + c;
      bool ok = f.size() == 7;
      for (std::size_t i = 0; ok && i < 7; ++i) ok = f[i] == kColumns[i];
      if (!ok) fail("expected the header '" + want + "', got '" + std::string(line) + "'");
      header = true;
      continue;
    }
    if (f.size() != 7) fail("expected 7 fields, got " + std::to_string(f.size()));
    MetricRow r;
    r.experiment = std::string(f[0]);
    if (r.experiment.empty()) fail("empty experiment");
    int* ints[] = {&r.phase, &r.run, &r.epoch};
    for (int k = 0; k < 3; ++k) {
      const std::string s(f[1 + k]);
      char* stop = nullptr;
      const long v = std::strtol(s.c_str(), &stop, 10);
      if (s.empty() || *stop != '\0' || v < 0 || v > 1000000)
        fail(std::string(kColumns[1 + k]) + " '" + s + "' is not a non-negative integer");
      *ints[k] = static_cast<int>(v);
    }
    r.condition = std::string(f[4]);
    if (!valid_condition(r.condition))
      fail("condition '" + r.condition + "' is not raw, MIW, WS0..WS5 or -");
    r.metric = std::string(f[5]);
    // Only the metrics the trainer writes (analysis/METRICS.md): a misspelt name would
    // otherwise be read and silently left out of every test.
    if (!known_metric(r.metric))
      fail("unknown metric '" + r.metric + "' (expected one of " + known_metrics() + ")");
    if ((r.metric == "markers") == (r.condition == "-"))
      fail(r.metric == "markers" ? "markers rows need a condition (raw, MIW, WSk)"
                                 : r.metric + " rows take the condition '-'");
    const std::string v(f[6]);
    char* stop = nullptr;
    r.value = std::strtod(v.c_str(), &stop);
    if (v.empty() || *stop != '\0' || !std::isfinite(r.value) ||
        v.find_first_of("xXpP") != std::string::npos)  // strtod reads "0x10" as 16
      fail("value '" + v + "' is not a finite number");
    if (!seen.emplace(r.experiment, r.phase, r.run, r.epoch, r.condition, r.metric).second)
      fail("duplicate row for experiment " + r.experiment + " phase " + std::to_string(r.phase) +
           " run " + std::to_string(r.run) + " epoch " + std::to_string(r.epoch) + " " +
           r.condition + " " + r.metric);
    rows.push_back(std::move(r));
  }
  if (!header) throw InputError(name + ": empty file (expected the metrics header)");
  return rows;
}

std::vector<MetricRow> read_metrics_csv(const std::filesystem::path& path) {
  return parse_metrics_csv(read_file(path), path.string());
}

std::vector<MetricRow> read_metrics_csvs(const std::vector<std::filesystem::path>& paths) {
  std::vector<MetricRow> all;
  std::map<std::tuple<std::string, int, int, int, std::string, std::string>, std::size_t> seen;
  for (std::size_t f = 0; f < paths.size(); ++f) {
    for (MetricRow& r : read_metrics_csv(paths[f])) {
      const auto [it, fresh] =
          seen.emplace(std::tuple{r.experiment, r.phase, r.run, r.epoch, r.condition, r.metric}, f);
      if (!fresh)
        throw InputError(paths[f].string() + ": exp " + r.experiment + " phase " +
                         std::to_string(r.phase) + " run " + std::to_string(r.run) + " epoch " +
                         std::to_string(r.epoch) + " " + r.condition + " " + r.metric +
                         " is also in " + paths[it->second].string() +
                         " (the same experiment given twice?)");
      all.push_back(std::move(r));
    }
  }
  return all;
}

}  // namespace efference::report
