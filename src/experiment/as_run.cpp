#include "experiment/as_run.hpp"

#include <fstream>
#include <regex>

#include "core/error.hpp"

namespace efference::experiment {

namespace {
constexpr const char* kPrefix = "# as run: ";
}  // namespace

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
    if (d.test_only) s += " (its test part stored)";
    s += "\n";
  }
  return s;
}

std::optional<AsRun> read_as_run(const std::filesystem::path& job_toml) {
  std::ifstream in(job_toml);
  if (!in) throw InputError(job_toml.string() + ": cannot be read");
  static const std::regex reps(R"(# as run: reps = (\d+)( \(--reps (\d+)\))?)");
  static const std::regex dataset(
      R"(# as run: dataset ([^ ]+) = (.+), (\d+) samples( \(its test part stored\))?)");
  AsRun a;
  std::string line;
  bool has_reps = false;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.rfind(kPrefix, 0) != 0) continue;
    std::smatch m;
    if (std::regex_match(line, m, reps)) {
      a.reps = std::stoi(m[1]);
      if (m[3].matched) a.reps_flag = std::stoi(m[3]);
      has_reps = true;
    } else if (std::regex_match(line, m, dataset)) {
      a.datasets.push_back(
          {m[1], std::filesystem::path(m[2].str()), std::stoll(m[3]), m[4].matched});
    } else {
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
