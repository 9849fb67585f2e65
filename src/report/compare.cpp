// The paper's numbers beside the reproduction's: one row per printed number, `holds` from
// the significance (and the stated direction) of the finding it belongs to, `consistent`
// from the paper's check against itself.
#include "report/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "core/atomic_dir.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "core/stop.hpp"
#include "report/html_report.hpp"
#include "report/ours.hpp"
#include "report/paper_check.hpp"
#include "report/paper_figures.hpp"
#include "report/sequence.hpp"

namespace efference::report {
namespace {

std::string yes_no(bool b) { return b ? "yes" : "no"; }

std::string consistent_of(const Check& c) {
  if (!c.checked) return "-";
  return yes_no(c.consistent);
}

std::string p_text(double p) {
  const std::string s = format_p(p);  // "p < 0.0001" or "p = 0.0069"
  return s.compare(0, 4, "p = ") == 0 ? s.substr(4) : s.substr(2);
}

std::string claim_text(bool significant) { return significant ? "significant" : "not significant"; }

// The finding holds: the same significance and, where the paper states a direction of a
// significant difference, the same direction.
std::string holds(std::optional<bool> paper_sig, const std::string& paper_larger, const Ours& o) {
  if (!paper_sig || !o.available) return "-";
  if (*paper_sig != o.significant) return "no";
  if (*paper_sig && !paper_larger.empty()) return yes_no(o.larger == paper_larger);
  return "yes";
}

void join(std::string& note, const std::string& more) {
  if (!more.empty()) note += (note.empty() ? "" : "; ") + more;
}

class Builder {
 public:
  Builder(const PaperNumbers& paper, const Analysis& a) : paper_(paper), a_(a) {
    for (const PaperTest& t : paper.tests)
      if (t.phase > 0) phased_.push_back(t.what + "/" + t.experiment);
  }

  void add_test(const PaperTest& t) {
    const double alpha = paper_.alpha;
    const TestBlock* b = find_block(a_, t);
    const TestCheck k = check_test(t, alpha);
    const Ours o = ours_test(b, alpha);
    const std::optional<bool> sig = test_significant(t, alpha);
    auto num = [&](const std::string& q, const std::optional<Printed>& v, double ours,
                   bool finding) {
      if (!v) return;
      SideBySideRow& r = row(t, "omnibus", q, v->text);
      r.ours = o.available ? format_like(ours, *v) : "-";
      r.holds = finding ? holds(sig, "", o) : "-";
      r.note = o.available ? "" : o.why;
    };
    const auto& om = b ? b->omnibus : stats::T1wayResult{};
    num("F", t.F, om.F, true);
    num("df1", t.df1, om.df1, false);
    num("df2", t.df2, om.df2, false);
    if (t.p) {
      SideBySideRow& r = row(t, "omnibus", "p", t.p->text);
      r.ours = o.available ? p_text(o.p) : "-";
      r.holds = holds(sig, "", o);
      r.consistent = consistent_of(k.p);
      r.note = k.p.note;
      join(r.note, o.available ? "" : o.why);
    }
    if (t.significant) {
      SideBySideRow& r = row(t, "omnibus", "claim", claim_text(*t.significant));
      r.ours = o.available ? claim_text(o.significant) : "-";
      r.holds = holds(t.significant, "", o);
      r.consistent = consistent_of(k.claim);
      r.note = k.claim.note;
      join(r.note, o.available ? "" : o.why);
    }
    for (const PaperGroup& g : t.groups) add_group(t, g, b);
    for (std::size_t i = 0; i < t.pairs.size(); ++i) add_pair(t, t.pairs[i], k.pairs[i], b);
  }

  std::vector<SideBySideRow> rows;

 private:
  SideBySideRow& row(const PaperTest& t, const std::string& item, const std::string& q,
                     const std::string& paper_text, const std::string& where = "") {
    SideBySideRow r;
    r.where = where.empty() ? t.where : where;
    r.what = t.what;
    r.experiment = t.experiment;
    r.phase = t.phase;
    r.phased =
        std::find(phased_.begin(), phased_.end(), t.what + "/" + t.experiment) != phased_.end();
    r.item = item;
    r.quantity = q;
    r.paper = paper_text;
    r.ours = "-";
    r.holds = "-";
    r.consistent = "-";
    rows.push_back(std::move(r));
    return rows.back();
  }

  // The group the others are compared with: MIW, or the first experiment of a val_loss test.
  static std::string reference(const PaperTest& t) {
    if (t.what == "markers") return metrics::attenuated_conditions().front();
    return val_loss_group(t.experiment.substr(0, t.experiment.find(',')));
  }

  void add_group(const PaperTest& t, const PaperGroup& g, const TestBlock* b) {
    const double alpha = paper_.alpha;
    const GroupStats* ours = find_group(b, g.name);
    const std::string ref = reference(t);
    const std::string why =
        ours ? "" : (b ? "no group " + g.name + " in our analysis" : ours_test(b, alpha).why);
    if (g.M) {
      SideBySideRow& r = row(t, g.name, "M", g.M->text, g.where);
      r.ours = ours ? format_like(ours->mean, *g.M) : "-";
      r.note = why;
      const PaperGroup* pref = nullptr;
      for (const PaperGroup& x : t.groups)
        if (x.name == ref) pref = &x;
      const GroupStats* oref = find_group(b, ref);
      if (g.name == ref && t.what == "markers") {
        // MIW's M is its gain over the raw baseline: the finding is its sign.
        if (ours) r.holds = yes_no((ours->mean > 0) == (g.M->value > 0));
        join(r.note, "holds: the sign of the gain over the raw baseline");
      } else if (g.name != ref && ours && oref) {
        // Another group's M: the finding is its comparison with the reference.
        std::optional<bool> sig;
        for (const PaperPair& s : t.pairs)
          if ((s.a == ref && s.b == g.name) || (s.b == ref && s.a == g.name))
            sig = pair_significant(s, alpha);
        std::string larger;
        if (pref && pref->M && g.M->value != pref->M->value)
          larger = g.M->value > pref->M->value ? g.name : ref;
        Ours o = ours_pair(b, ref, g.name, alpha);
        if (o.available)
          o.larger = ours->mean > oref->mean ? g.name : (ours->mean < oref->mean ? ref : "");
        r.holds = holds(sig, larger, o);
        join(r.note, "holds: " + ref + " vs " + g.name);
      }
    }
    if (g.SD) {
      SideBySideRow& r = row(t, g.name, "SD", g.SD->text, g.where);
      r.ours = ours ? format_like(ours->sd, *g.SD) : "-";
      r.note = why;
    }
  }

  void add_pair(const PaperTest& t, const PaperPair& s, const Check& k, const TestBlock* b) {
    const double alpha = paper_.alpha;
    const Ours o = ours_pair(b, s.a, s.b, alpha);
    const std::string item = s.a + " vs " + s.b;
    std::string q, paper_text, ours_text = "-";
    if (s.p) {
      q = "p";
      paper_text = s.p->text;
      if (o.available) ours_text = o.has_p ? p_text(o.p) : "n.s.";
    } else if (!s.mark.empty()) {
      q = "mark";
      paper_text = s.mark;
      if (o.available) ours_text = o.has_p ? significance_mark(o.p) : "n.s.";
    } else {
      q = "claim";
      paper_text = claim_text(*s.significant);
      if (o.available) ours_text = claim_text(o.significant);
    }
    if (!s.larger.empty()) paper_text += ", " + s.larger + " larger";
    if (o.available && o.significant && !o.larger.empty()) ours_text += ", " + o.larger + " larger";
    SideBySideRow& r = row(t, item, q, paper_text, s.where);
    r.ours = ours_text;
    r.holds = holds(pair_significant(s, alpha), s.larger, o);
    r.consistent = consistent_of(k);
    r.note = k.note;
    join(r.note, o.why);
  }

  const PaperNumbers& paper_;
  const Analysis& a_;
  std::vector<std::string> phased_;
};

}  // namespace

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  auto digit = [](char c) { return c >= '0' && c <= '9'; };
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && digit(a[i2])) ++i2;
      while (j2 < b.size() && digit(b[j2])) ++j2;
      const long long x = std::atoll(a.substr(i, i2 - i).c_str());
      const long long y = std::atoll(b.substr(j, j2 - j).c_str());
      if (x != y) return x < y;
      i = i2;
      j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

SideBySide compare(const PaperNumbers& paper, const Analysis& ours,
                   const std::vector<std::string>& inputs) {
  SideBySide s;
  s.paper_name = std::filesystem::path(paper.source).filename().string();
  s.paper_hash = paper.hash;
  s.inputs = inputs;
  s.options = ours.options;
  s.alpha = paper.alpha;
  Builder b(paper, ours);
  for (const PaperTest& t : paper.tests) b.add_test(t);
  s.rows = std::move(b.rows);
  return s;
}

std::vector<const SideBySideRow*> inconsistent_rows(const SideBySide& s) {
  std::vector<const SideBySideRow*> out;
  for (const SideBySideRow& r : s.rows)
    if (r.consistent == "no") out.push_back(&r);
  return out;
}

RowCounts count_rows(const SideBySide& s) {
  RowCounts c;
  for (const SideBySideRow& r : s.rows) {
    (r.holds == "yes" ? c.holds : r.holds == "no" ? c.fails : c.not_a_finding) += 1;
    c.inconsistent += r.consistent == "no";
  }
  return c;
}

std::vector<std::filesystem::path> find_metrics_files(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir.string() + ": not a directory (expected a reproduction's output)");
  // A missing metrics.csv is an answer, not an error: the probes get their own error code,
  // so that only the listing's own failure is reported (a reproduction's data/ has none).
  auto has_metrics = [](const fs::path& d) {
    std::error_code probe;
    return fs::is_regular_file(d / "metrics.csv", probe);
  };
  std::vector<std::string> rel;
  if (has_metrics(dir)) rel.push_back("metrics.csv");
  fs::directory_iterator it(dir, ec);
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    std::error_code probe;
    if (it->is_directory(probe) && has_metrics(it->path()))
      rel.push_back(it->path().filename().string() + "/metrics.csv");
  }
  if (ec) throw IoError("cannot list " + dir.string() + ": " + ec.message());
  if (rel.empty())
    throw InputError(dir.string() + ": no metrics.csv in it or in its subdirectories");
  std::sort(rel.begin(), rel.end(), natural_less);
  std::vector<fs::path> out;
  out.reserve(rel.size());
  for (const auto& r : rel) out.push_back(dir / r);
  return out;
}

SequenceRun find_sequence_run(const std::filesystem::path& dir,
                              const std::vector<std::filesystem::path>& metrics) {
  namespace fs = std::filesystem;
  SequenceRun r;
  std::error_code ec;
  for (const fs::path& m : metrics) {
    const fs::path c = m.parent_path() / "exp1" / "run00" / "checkpoint.bin";
    if (fs::is_regular_file(c, ec)) {
      r.checkpoint = c;
      break;
    }
  }
  std::vector<fs::path> ds1;
  for (fs::directory_iterator it(dir / "data", ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.rfind("ds1-", 0) == 0 && it->path().extension() == ".h5") ds1.push_back(it->path());
  }
  std::sort(ds1.begin(), ds1.end());
  if (!ds1.empty()) r.data = ds1.front();
  if (r.checkpoint.empty() || r.data.empty()) return {};
  return r;
}

namespace {

std::vector<FrameSeries> frame_series(const std::vector<FrameRun>& runs,
                                      const std::string& source) {
  std::vector<FrameSeries> out;
  for (const FrameRun& r : runs) {
    FrameSeries s;
    s.run = "exp " + std::to_string(r.experiment) + " run " + std::to_string(r.run);
    s.source = source;
    for (const FrameValues& f : r.frames) {
      s.arm_share.push_back(f.arm_share);
      s.visual.push_back(f.miw[0]);
    }
    out.push_back(std::move(s));
  }
  return out;
}

// Figs. 5/6: drawn into OUT/sequence/ from run 0 of exp. 1 if it is at hand, else the frames
// a reproduction keeps in DIR/sequence/frames.csv; names the written files in `names`.
std::vector<FrameSeries> sequence_frames(const std::filesystem::path& dir,
                                         const std::vector<std::filesystem::path>& files,
                                         const std::filesystem::path& tmp,
                                         const CompareOptions& opt, std::vector<std::string>& names,
                                         std::string& note) {
  namespace fs = std::filesystem;
  const SequenceRun run = opt.sequence ? find_sequence_run(dir, files) : SequenceRun{};
  if (!run.checkpoint.empty()) {
    SequenceOptions so;
    so.figures = opt.figures;
    so.python = opt.python;
    so.figures_script = opt.figures_script;
    const SequenceOutcome o = write_sequences(run.checkpoint, run.data, tmp / "sequence", so);
    for (const fs::path& p : o.written) names.push_back("sequence/" + p.filename().string());
    const std::string from = run.checkpoint.lexically_relative(dir).generic_string();
    note = "Figs. 5/6 from " + from + " on " + run.data.lexically_relative(dir).generic_string();
    if (!o.figures_note.empty()) note += " (" + o.figures_note + ")";
    return frame_series({o.frames}, "sequence/frames.csv of " + from);
  }
  const fs::path kept = dir / "sequence" / "frames.csv";
  std::error_code ec;
  if (fs::is_regular_file(kept, ec)) {
    note = "Figs. 5/6 finding from " + kept.string();
    return frame_series(read_frames_csv(kept), "sequence/frames.csv");
  }
  note =
      "no Figs. 5/6: no exp1/run00/checkpoint.bin beside the metrics with DIR/data/ds1-*.h5, "
      "nor DIR/sequence/frames.csv";
  return {};
}

}  // namespace

CompareOutcome compare_reproduction(const std::filesystem::path& dir,
                                    const std::filesystem::path& paper_path,
                                    const std::filesystem::path& out, const CompareOptions& opt) {
  // OUT is replaced as a whole: not the root, not a folder holding what compare reads, not a
  // folder a running job holds, not a folder of other files.
  check_output_path(out, {dir, paper_path});
  const PaperNumbers paper = read_paper_numbers(paper_path);
  const std::vector<std::filesystem::path> files = find_metrics_files(dir);
  {
    std::vector<std::filesystem::path> inputs(files);
    inputs.push_back(paper_path);
    check_output_path(out, inputs);
  }
  const OutputLock lock = OutputLock::existing(out, "efference compare");
  // Everything compare writes: the tables below, the paper's figures and Figs. 5 and 6.
  check_replaceable(out,
                    {"compare.md", "compare.csv", "compare.tex", "findings.md", "findings.csv",
                     "findings.tex", kReportFile, "figures", "sequence"},
                    "compare");
  std::vector<std::string> inputs;
  inputs.reserve(files.size());
  for (const auto& f : files) inputs.push_back(f.lexically_relative(dir).generic_string());
  AnalyseOptions ao = opt.analyse;
  ao.alpha = paper.alpha;  // `holds` compares significance at the paper's level
  const std::vector<MetricRow> rows = metrics::read_csvs(files);
  const Analysis analysis = analyse(rows, ao);
  CompareOutcome res;
  res.table = compare(paper, analysis, inputs);
  AtomicDir tmp(out);
  std::vector<std::string> names;
  const std::vector<FrameSeries> frames =
      sequence_frames(dir, files, tmp.temp_path(), opt, names, res.sequence_note);
  res.findings = findings(paper, analysis, rows, inputs, frames);
  const std::pair<const char*, std::string> docs[] = {
      {"compare.md", side_by_side_markdown(res.table)},
      {"compare.csv", side_by_side_csv(res.table)},
      {"compare.tex", side_by_side_latex(res.table)},
      {"findings.md", findings_markdown(res.findings)},
      {"findings.csv", findings_csv(res.findings)},
      {"findings.tex", findings_latex(res.findings)},
  };
  for (const auto& [name, text] : docs) {
    write_file_atomic(tmp.temp_path() / name, text);
    names.push_back(name);
  }
  if (opt.figures) {
    FigureRun f =
        draw_paper_figures(files, tmp.temp_path() / "figures", opt.python, opt.figures_script);
    res.figures_note = f.note;
    for (const auto& n : f.files) names.push_back("figures/" + n);
  } else {
    res.figures_note = "figures not drawn (--no-figures)";
  }
  ReportPage page;
  page.findings = &res.findings;
  page.figures = read_figures({tmp.temp_path() / "figures", tmp.temp_path() / "sequence"});
  page.figures_note = res.figures_note.empty() ? "the figure script drew none" : res.figures_note;
  page.jobs = report_jobs(dir, files);
  write_file_atomic(tmp.temp_path() / kReportFile, report_html(page));
  names.emplace_back(kReportFile);
  throw_if_stop_requested("compare " + out.string(),
                          "its temporaries are removed and the earlier output kept");
  tmp.commit();
  std::sort(names.begin(), names.end());
  for (const auto& n : names) res.written.push_back(out / n);
  return res;
}

}  // namespace efference::report
