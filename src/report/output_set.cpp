#include "report/output_set.hpp"

#include <string>

#include "core/atomic_dir.hpp"
#include "core/output_dir.hpp"
#include "core/stop.hpp"

namespace efference::report {
namespace fs = std::filesystem;

namespace {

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
  // DIR holds tables/ and figures/ and nothing else (".analysis.tmp.*": staging directories
  // of earlier versions, which went inside), so it is replaced as a whole.
  check_replaceable(dir, {"tables", "figures", ".analysis.tmp.*"}, "analyse");
  const fs::path parent = normal_path(dir).parent_path();
  create_output_dir(parent);
  AtomicDir stage(dir);
  WrittenSet w;
  w.tables = moved(write_tables(a, stage.temp_path()), stage.temp_path(), dir);
  w.figures = moved(write_figures(rows, stage.temp_path()), stage.temp_path(), dir);
  throw_if_stop_requested("analyse " + dir.string(),
                          "its temporaries are removed and the earlier tables and figures kept");
  stage.commit();  // one rename: the old tables and figures or the new, never a mix
  return w;
}

}  // namespace efference::report
