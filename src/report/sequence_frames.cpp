// frames.csv: numbers with 9 significant digits, runs one after another.
#include "report/sequence_frames.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace efference::report {
namespace {

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t c = line.find(',', start);
    out.push_back(line.substr(start, c == std::string_view::npos ? c : c - start));
    if (c == std::string_view::npos) return out;
    start = c + 1;
  }
}

double number(std::string_view field, const std::string& where, const char* column) {
  const std::string s(field);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw InputError(where + ": field '" + column + "': expected a finite number, got '" + s + "'");
  return v;
}

}  // namespace

std::string format_frames_csv(const std::vector<FrameRun>& runs) {
  std::string t = std::string(kFramesHeader) + "\n";
  char b[256];
  for (const FrameRun& r : runs)
    for (const FrameValues& f : r.frames) {
      std::snprintf(b, sizeof b, "%d,%d,%lld,%d,%.9g,%.9g,%.9g,%.9g,%.9g\n", r.experiment, r.run,
                    static_cast<long long>(f.sample), f.episode, f.arm_share, f.arm_moving,
                    f.miw[0], f.miw[1], f.miw[2]);
      t += b;
    }
  return t;
}

std::vector<FrameRun> parse_frames_csv(std::string_view text, const std::string& name) {
  static const char* columns[] = {"experiment", "run",         "sample",
                                  "episode",    "arm_share",   "arm_moving",
                                  "miw_visual", "miw_proprio", "miw_motor"};
  std::vector<FrameRun> runs;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    const std::string where = name + ":" + std::to_string(++line_no);
    if (line_no == 1) {
      if (line != kFramesHeader)
        throw InputError(where + ": expected the header '" + kFramesHeader + "'");
      continue;
    }
    const auto f = split(line);
    if (f.size() != std::size(columns))
      throw InputError(where + ": expected " + std::to_string(std::size(columns)) +
                       " fields, got " + std::to_string(f.size()));
    double v[std::size(columns)];
    for (std::size_t i = 0; i < f.size(); ++i) v[i] = number(f[i], where, columns[i]);
    const int e = static_cast<int>(v[0]), r = static_cast<int>(v[1]);
    if (runs.empty() || runs.back().experiment != e || runs.back().run != r)
      runs.push_back(FrameRun{e, r, {}});
    runs.back().frames.push_back(FrameValues{
        static_cast<std::int64_t>(v[2]), static_cast<int>(v[3]), v[4], v[5], {v[6], v[7], v[8]}});
  }
  if (line_no == 0)
    throw InputError(name + ": empty (expected the header '" + kFramesHeader + "')");
  return runs;
}

std::vector<FrameRun> read_frames_csv(const std::filesystem::path& path) {
  return parse_frames_csv(read_file(path), path.string());
}

}  // namespace efference::report
