// job.toml's header and stages.csv: written by `efference run`, read by the report.
#include "report/run_record.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "core/version.hpp"

namespace efference::report {
namespace {

constexpr const char* kStagesHeader = "stage,what,seconds";
constexpr std::string_view kVersionPrefix = "# efference ";
constexpr std::string_view kLibrariesPrefix = "# libraries ";
constexpr std::string_view kHashPrefix = "# config hash ";
constexpr std::string_view kSeedPrefix = "# seed ";

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// The header's fields; the configuration itself is not shown.
void parse_job_text(const std::string& text, JobRecord& r) {
  for_each_line(text, [&](std::size_t, std::string_view line) {
    if (starts_with(line, kVersionPrefix)) r.version = line.substr(kVersionPrefix.size());
    if (starts_with(line, kLibrariesPrefix)) r.libraries = line.substr(kLibrariesPrefix.size());
    if (starts_with(line, kHashPrefix)) r.config_hash = line.substr(kHashPrefix.size());
    if (starts_with(line, kSeedPrefix)) r.seed = line.substr(kSeedPrefix.size());
  });
}

}  // namespace

std::string job_record_text(const std::string& config_hash, std::uint64_t seed,
                            const std::string& canonical) {
  return std::string(kVersionPrefix) + efference_version() + "\n" + std::string(kLibrariesPrefix) +
         library_versions() + "\n" + std::string(kHashPrefix) + config_hash + "\n" +
         std::string(kSeedPrefix) + std::to_string(seed) + "\n" + canonical;
}

std::string stages_csv(const std::vector<StageTime>& rows) {
  std::string out = std::string(kStagesHeader) + "\n";
  for (const StageTime& s : rows) {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.1f", s.seconds);
    out += s.stage + "," + s.what + "," + seconds + "\n";
  }
  return out;
}

std::vector<StageTime> read_stages_csv(const std::filesystem::path& file) {
  const std::string text = read_file(file);
  std::vector<StageTime> rows;
  for_each_line(text, [&](std::size_t no, std::string_view line) {
    if (no == 1 && line == kStagesHeader) return;
    const std::size_t a = line.find(','), b = line.rfind(',');
    char* end = nullptr;
    const std::string num(b == std::string_view::npos ? "" : line.substr(b + 1));
    const double seconds = std::strtod(num.c_str(), &end);
    if (a == b || num.empty() || *end != '\0')
      throw InputError(file.string() + ":" + std::to_string(no) +
                       ": expected stage,what,seconds, got '" + std::string(line) + "'");
    rows.push_back(
        {std::string(line.substr(0, a)), std::string(line.substr(a + 1, b - a - 1)), seconds});
  });
  return rows;
}

void append_stage_times(const std::filesystem::path& file, const std::vector<StageTime>& rows) {
  std::error_code ec;
  std::vector<StageTime> all =
      std::filesystem::is_regular_file(file, ec) ? read_stages_csv(file) : std::vector<StageTime>{};
  all.insert(all.end(), rows.begin(), rows.end());
  write_file_atomic(file, stages_csv(all));
}

std::string stages_file_name(int first_run, int last_run, bool slice) {
  if (!slice) return kStagesFile;
  return "stages-runs-" + std::to_string(first_run) + "-" + std::to_string(last_run) + ".csv";
}

JobRecord read_job_record(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  JobRecord r;
  std::error_code ec;
  if (fs::is_regular_file(dir / kJobFile, ec)) {
    r.has_job = true;
    parse_job_text(read_file(dir / kJobFile), r);
  }
  std::vector<fs::path> files;
  for (fs::directory_iterator it(dir, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (starts_with(n, "stages") && it->path().extension() == ".csv") files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    const std::vector<StageTime> rows = read_stages_csv(f);
    r.stages.insert(r.stages.end(), rows.begin(), rows.end());
    r.has_stages = true;
  }
  return r;
}

}  // namespace efference::report
