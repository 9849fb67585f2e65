// Writing and reading the tidy metrics file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <tuple>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "metrics/metrics.hpp"

namespace efference::metrics {
namespace {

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

bool contains(const std::vector<std::string>& names, std::string_view s) {
  return std::find(names.begin(), names.end(), s) != names.end();
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& k : names) s += (s.empty() ? "" : ", ") + k;
  return s;
}

using Key = std::tuple<std::string, int, int, int, std::string, std::string>;
Key key_of(const MetricRow& r) {
  return {r.experiment, r.phase, r.run, r.epoch, r.condition, r.metric};
}

}  // namespace

std::string format_csv(std::span<const MetricRow> rows) {
  std::string out = header() + "\n";
  char buf[64];
  for (const auto& r : rows) {
    out += r.experiment + "," + std::to_string(r.phase) + "," + std::to_string(r.run) + "," +
           std::to_string(r.epoch) + "," + r.condition + "," + r.metric + ",";
    std::snprintf(buf, sizeof buf, "%.9g", r.value);
    out += buf;
    out += '\n';
  }
  return out;
}

void write_csv(const std::filesystem::path& path, std::span<const MetricRow> rows) {
  write_file_atomic(path, format_csv(rows));
}

std::vector<MetricRow> parse_csv(std::string_view text, const std::string& name) {
  constexpr std::size_t kFields = std::size(kColumns);
  std::vector<MetricRow> rows;
  std::set<Key> seen;
  bool have_header = false;
  for_each_line(text, [&](std::size_t line_no, std::string_view line) {
    auto fail = [&](const std::string& what) {
      throw InputError(name + ":" + std::to_string(line_no) + ": " + what);
    };
    const std::vector<std::string_view> f = split(line);
    if (!have_header) {
      bool ok = f.size() == kFields;
      for (std::size_t i = 0; ok && i < kFields; ++i) ok = f[i] == kColumns[i];
      if (!ok)
        fail("expected the header '" + header() + "', got '" + visible(line) + "'" +
             bom_hint(line));
      have_header = true;
      return;
    }
    if (f.size() != kFields)
      fail("expected " + std::to_string(kFields) + " fields, got " + std::to_string(f.size()));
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
    if (r.condition != kNoCondition && !known_condition(r.condition))
      fail("condition '" + r.condition + "' is not raw, MIW, WS0..WS" +
           std::to_string(kWeightSets - 1) + ", " + kSoftPoisson + ", " + kSoftWeighted +
           ", ramp_WSa_WSb, switch_WSa_WSb or -");
    r.metric = std::string(f[5]);
    if (!contains(metric_names(), r.metric))
      fail("unknown metric '" + r.metric + "' (expected one of " + joined(metric_names()) + ")");
    if (r.metric == "markers" && r.condition == kNoCondition)
      fail("markers rows need a condition (raw, MIW, WSk, soft_*, a schedule)");
    const bool per_condition = contains(condition_mask_metrics(), r.metric);
    if (r.metric != "markers" && r.condition != kNoCondition &&
        (!per_condition || r.condition == "raw"))
      fail(per_condition ? r.metric +
                               " rows take the condition '-' or an attenuated one (MIW, "
                               "WSk, soft_*, a schedule), not raw"
                         : r.metric + " rows take the condition '-'");
    const std::string v(f[6]);
    char* stop = nullptr;
    r.value = std::strtod(v.c_str(), &stop);
    if (v.empty() || *stop != '\0' || !std::isfinite(r.value) ||
        v.find_first_of("xXpP") != std::string::npos)  // strtod reads "0x10" as 16
      fail("value '" + v + "' is not a finite number");
    if (!seen.insert(key_of(r)).second)
      fail("duplicate row for experiment " + r.experiment + " phase " + std::to_string(r.phase) +
           " run " + std::to_string(r.run) + " epoch " + std::to_string(r.epoch) + " " +
           r.condition + " " + r.metric);
    rows.push_back(std::move(r));
  });
  if (!have_header) throw InputError(name + ": empty file (expected the metrics header)");
  return rows;
}

std::vector<MetricRow> read_csv(const std::filesystem::path& path) {
  return parse_csv(read_file(path), path.string());
}

std::vector<MetricRow> read_csvs(const std::vector<std::filesystem::path>& paths) {
  std::vector<MetricRow> all;
  std::map<Key, std::size_t> seen;
  for (std::size_t f = 0; f < paths.size(); ++f) {
    for (MetricRow& r : read_csv(paths[f])) {
      const auto [it, fresh] = seen.emplace(key_of(r), f);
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

}  // namespace efference::metrics
