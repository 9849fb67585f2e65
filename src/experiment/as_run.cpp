#include "experiment/as_run.hpp"

#include <fstream>

#include "core/error.hpp"

namespace efference::experiment {

namespace {

constexpr const char* kPrefix = "# as run: ";
constexpr const char* kTestPart = " (its test part stored)";

// A whole non-negative decimal number, or nothing.
std::optional<long long> number(const std::string& s) {
  if (s.empty() || s.size() > 18 || s.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  return std::stoll(s);
}

bool ends_with(const std::string& s, const std::string& end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

// "reps = N" or "reps = N (--reps M)".
bool parse_reps(const std::string& rest, AsRun& a) {
  if (rest.rfind("reps = ", 0) != 0) return false;
  std::string v = rest.substr(7);
  std::optional<long long> flag;
  if (const auto p = v.find(" (--reps "); p != std::string::npos && ends_with(v, ")")) {
    flag = number(v.substr(p + 9, v.size() - p - 10));
    if (!flag) return false;
    v = v.substr(0, p);
  }
  const auto reps = number(v);
  if (!reps || *reps < 1 || *reps > 10000) return false;
  a.reps = static_cast<int>(*reps);
  if (flag) a.reps_flag = static_cast<int>(*flag);
  return true;
}

// "dataset NAME = FILE, N samples" with " (its test part stored)" or not.
bool parse_dataset(const std::string& rest, AsRun& a) {
  if (rest.rfind("dataset ", 0) != 0) return false;
  std::string v = rest.substr(8);
  AsRunDataset d;
  d.test_only = ends_with(v, kTestPart);
  if (d.test_only) v.resize(v.size() - std::string(kTestPart).size());
  if (!ends_with(v, " samples")) return false;
  v.resize(v.size() - 8);
  const auto eq = v.find(" = "), comma = v.rfind(", ");
  if (eq == std::string::npos || comma == std::string::npos || comma < eq) return false;
  d.name = v.substr(0, eq);
  d.file = v.substr(eq + 3, comma - eq - 3);
  const auto samples = number(v.substr(comma + 2));
  if (d.name.empty() || d.file.empty() || !samples) return false;
  d.samples = *samples;
  a.datasets.push_back(std::move(d));
  return true;
}

}  // namespace

AsRun as_run_of(const std::vector<DatasetSpec>& datasets, int reps, std::optional<int> reps_flag) {
  AsRun a{reps, reps_flag, {}};
  a.datasets.reserve(datasets.size());
  for (const DatasetSpec& d : datasets)
    a.datasets.push_back({d.name, d.file, d.job.dataset.samples, d.job.dataset.test_only});
  return a;
}

std::string as_run_text(const AsRun& a) {
  std::string s = "\n";
  s += kPrefix;
  s += "reps = " + std::to_string(a.reps);
  if (a.reps_flag) s += " (--reps " + std::to_string(*a.reps_flag) + ")";
  s += "\n";
  for (const AsRunDataset& d : a.datasets) {
    s += kPrefix;
    s += "dataset " + d.name + " = " + d.file.string() + ", " + std::to_string(d.samples) +
         " samples";
    if (d.test_only) s += kTestPart;
    s += "\n";
  }
  return s;
}

std::optional<AsRun> read_as_run(const std::filesystem::path& job_toml) {
  std::ifstream in(job_toml);
  if (!in) throw InputError(job_toml.string() + ": cannot be read");
  AsRun a;
  std::string line;
  bool has_reps = false;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.rfind(kPrefix, 0) != 0) continue;
    const std::string rest = line.substr(std::string(kPrefix).size());
    if (parse_reps(rest, a)) {
      has_reps = true;
    } else if (!parse_dataset(rest, a)) {
      throw InputError(job_toml.string() + ":" + std::to_string(n) +
                       ": expected '# as run: reps = N' or '# as run: dataset NAME = FILE, N "
                       "samples', got '" +
                       line + "'");
    }
  }
  if (!has_reps) return std::nullopt;
  return a;
}

}  // namespace efference::experiment
