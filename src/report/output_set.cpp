#include "report/output_set.hpp"

#include <unistd.h>

#include <cstdio>
#include <string>

#include "core/error.hpp"
#include "core/output_dir.hpp"

namespace efference::report {
namespace fs = std::filesystem;

namespace {

void rename_or_throw(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec)
    throw IoError("cannot rename " + from.string() + " to " + to.string() + ": " + ec.message());
}

std::vector<fs::path> moved(const std::vector<fs::path>& files, const fs::path& from,
                            const fs::path& to) {
  std::vector<fs::path> out;
  out.reserve(files.size());
  for (const auto& f : files) out.push_back(to / f.lexically_relative(from));
  return out;
}

}  // namespace

WrittenSet write_analysis(const Analysis& a, const std::vector<MetricRow>& rows,
                          const fs::path& dir) {
  create_output_dir(dir);
  const std::string pid = std::to_string(::getpid());
  const fs::path stage = dir / (".analysis.tmp." + pid);
  std::error_code ec;
  fs::remove_all(stage, ec);
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(p, e);
    }
  } cleanup{stage};
  create_output_dir(stage);
  WrittenSet w;
  w.tables = moved(write_tables(a, stage), stage, dir);
  w.figures = moved(write_figures(rows, stage), stage, dir);

  // Everything is complete: swap each part in, keeping the old one until the new is placed.
  for (const char* part : {"tables", "figures"}) {
    const fs::path target = dir / part, fresh = stage / part,
                   old = stage / (std::string(part) + ".old");
    const bool had = fs::exists(target, ec);
    if (had) rename_or_throw(target, old);
    if (fs::exists(fresh, ec)) {
      try {
        rename_or_throw(fresh, target);
      } catch (...) {
        if (had) fs::rename(old, target, ec);
        throw;
      }
    }
  }
  return w;
}

}  // namespace efference::report
