#include "report/sweep_compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/atomic_dir.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "report/cells.hpp"
#include "report/paper_figures.hpp"
#include "report/run_record.hpp"

namespace efference::report {
namespace {

namespace fs = std::filesystem;

// The first two fields of a line of sweep.csv (variant, kind) and its last (settings),
// with csv_cell's quoting undone.
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      out.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

std::vector<fs::path> sweep_dirs(const fs::path& dir) {
  if (fs::is_regular_file(dir / kSweepFile)) return {dir};
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::is_regular_file(e.path() / kSweepFile)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// Every variant of the sweeps, in the first sweep's order, with its metrics files.
std::vector<SweepVariantFindings> collect_variants(const fs::path& dir) {
  std::vector<SweepVariantFindings> out;
  for (const fs::path& sweep : sweep_dirs(dir)) {
    std::ifstream in(sweep / kSweepFile);
    std::string line;
    if (!std::getline(in, line) || line != kSweepHeader)
      throw InputError((sweep / kSweepFile).string() + ":1: expected the header " + kSweepHeader);
    for (int n = 2; std::getline(in, line); ++n) {
      const auto f = csv_fields(line);
      if (f.size() != 6)
        throw InputError((sweep / kSweepFile).string() + ":" + std::to_string(n) +
                         ": expected 6 fields (" + std::string(kSweepHeader) + "), got " +
                         std::to_string(f.size()));
      auto it = std::find_if(out.begin(), out.end(), [&](const auto& v) { return v.name == f[0]; });
      if (it == out.end()) {
        out.push_back({f[0], f[5], {}, {}});
        it = out.end() - 1;
      }
      const fs::path m = sweep / f[0] / "metrics.csv";
      if (!fs::is_regular_file(m))
        throw InputError(m.string() + ": missing; the sweep's variant " + f[0] +
                         " has not finished (efference run --resume)");
      it->inputs.push_back(m);
    }
  }
  if (out.empty()) throw InputError(dir.string() + ": no sweep.csv in it or one level down");
  return out;
}

// Rows some variant has data for: a sweep of exps. 1-3 leaves the other experiments' rows
// "no data" in every variant, and the tables show only the others.
std::vector<std::size_t> rows_with_data(const std::vector<SweepVariantFindings>& v) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < v.front().findings.rows.size(); ++i)
    for (const auto& x : v)
      if (x.findings.rows[i].verdict != Verdict::NoData) {
        out.push_back(i);
        break;
      }
  return out;
}

std::string left_out(const std::vector<SweepVariantFindings>& v, std::size_t shown) {
  const std::size_t all = v.front().findings.rows.size();
  return shown == all ? ""
                      : std::to_string(all - shown) +
                            " findings with no data in any variant are left out; "
                            "robustness.csv holds every row.";
}

std::string verdicts_row(const std::vector<SweepVariantFindings>& v, std::size_t i,
                         const std::string& sep, std::string (*cell)(const std::string&)) {
  const Finding& f = v.front().findings.rows[i];
  std::string s = cell(to_string(f.kind)) + sep + cell(f.test) + sep + cell(f.item);
  for (const auto& x : v)
    s += sep + (i < x.findings.rows.size() ? to_string(x.findings.rows[i].verdict) : "-");
  return s;
}

}  // namespace

bool is_sweep_output(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && !sweep_dirs(dir).empty();
}

std::string robustness_markdown(const std::vector<SweepVariantFindings>& v) {
  std::string t =
      "# The paper's findings per variant\n\n| variant | settings | tally |\n|---|---|---|\n";
  for (const auto& x : v)
    t += "| " + md_cell(x.name) + " | " + md_cell(x.settings) + " | " +
         md_cell(tally_line(tally(x.findings))) + " |\n";
  t += "\n| kind | test | item";
  std::string rule = "|---|---|---";
  for (const auto& x : v) t += " | " + md_cell(x.name), rule += "|---";
  t += " |\n" + rule + "|\n";
  const std::vector<std::size_t> shown = rows_with_data(v);
  for (std::size_t i : shown) t += "| " + verdicts_row(v, i, " | ", md_cell) + " |\n";
  const std::string note = left_out(v, shown.size());
  return note.empty() ? t : t + "\n" + note + "\n";
}

std::string robustness_csv(const std::vector<SweepVariantFindings>& v) {
  std::string t = "variant,settings,kind,where,test,item,verdict,effect\n";
  for (const auto& x : v)
    for (const Finding& f : x.findings.rows) {
      char effect[32] = "";
      if (std::isfinite(f.effect)) std::snprintf(effect, sizeof effect, "%.9g", f.effect);
      t += csv_cell(x.name) + "," + csv_cell(x.settings) + "," + csv_cell(to_string(f.kind)) + "," +
           csv_cell(f.where) + "," + csv_cell(f.test) + "," + csv_cell(f.item) + "," +
           to_string(f.verdict) + "," + effect + "\n";
    }
  return t;
}

std::string robustness_latex(const std::vector<SweepVariantFindings>& v) {
  std::string t =
      "% efference compare: the paper's findings per sweep variant\n"
      "% needs \\usepackage{booktabs,longtable}\n\\begin{footnotesize}\n"
      "\\begin{longtable}{lll" +
      std::string(v.size(), 'l') +
      "}\n\\toprule\n"
      "Kind & Test & Item";
  for (const auto& x : v) t += " & " + tex_cell(x.name);
  t += " \\\\\n\\midrule\n\\endhead\n\\bottomrule\n\\endfoot\n";
  const std::vector<std::size_t> shown = rows_with_data(v);
  for (std::size_t i : shown) t += verdicts_row(v, i, " & ", tex_cell) + " \\\\\n";
  t += "\\end{longtable}\n\\end{footnotesize}\n";
  const std::string note = left_out(v, shown.size());
  return note.empty() ? t : t + "% " + note + "\n";
}

SweepCompareOutcome compare_sweep(const fs::path& dir, const fs::path& paper_path,
                                  const fs::path& out, const CompareOptions& opt) {
  check_output_path(out, {dir, paper_path});
  const OutputLock lock = OutputLock::existing(out, "efference compare");
  check_replaceable(out, {"robustness.md", "robustness.csv", "robustness.tex", "figures"},
                    "compare");
  const PaperNumbers paper = read_paper_numbers(paper_path);
  SweepCompareOutcome res;
  res.variants = collect_variants(dir);
  AnalyseOptions ao = opt.analyse;
  ao.alpha = paper.alpha;
  for (auto& v : res.variants) {
    std::vector<std::string> inputs;
    for (const auto& f : v.inputs) inputs.push_back(f.lexically_relative(dir).generic_string());
    const std::vector<MetricRow> rows = metrics::read_csvs(v.inputs);
    v.findings = findings(paper, analyse(rows, ao), rows, inputs);
  }
  for (const auto& v : res.variants)
    if (v.findings.rows.size() != res.variants.front().findings.rows.size())
      throw InputError(v.name + ": its metrics give " + std::to_string(v.findings.rows.size()) +
                       " findings, " + res.variants.front().name + "'s " +
                       std::to_string(res.variants.front().findings.rows.size()) +
                       " (the variants hold different experiments)");
  AtomicDir tmp(out);
  const std::pair<const char*, std::string> docs[] = {
      {"robustness.md", robustness_markdown(res.variants)},
      {"robustness.csv", robustness_csv(res.variants)},
      {"robustness.tex", robustness_latex(res.variants)}};
  std::vector<std::string> names;
  for (const auto& [name, text] : docs) {
    write_file_atomic(tmp.temp_path() / name, text);
    names.emplace_back(name);
  }
  if (opt.figures) {
    fs::path script = opt.figures_script;
    if (script.empty()) script = EFFERENCE_ROBUSTNESS_SCRIPT;
    const FigureRun f = run_figure_script({(tmp.temp_path() / "robustness.csv").string()},
                                          tmp.temp_path() / "figures", opt.python, script);
    res.figures_note = f.note;
    for (const auto& n : f.files) names.push_back("figures/" + n);
  }
  tmp.commit();
  for (const auto& n : names) res.written.push_back(out / n);
  return res;
}

}  // namespace efference::report
