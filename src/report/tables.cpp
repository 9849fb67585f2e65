// The paper's tables from an Analysis: tidy CSV, LaTeX (booktabs) and a text summary.
// GCC 12 reports a false -Wrestrict in std::string operator+ at -O3 (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"
#include <algorithm>
#include <cstdio>
#include <string>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "report/report.hpp"

namespace efference::report {
namespace {

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string shortg(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string fixed(double v, int digits) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// M and SD as the paper prints them: three decimals, or scientific for tiny values (losses).
std::string short_num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, std::abs(v) >= 0.001 || v == 0 ? "%.3f" : "%.3g", v);
  return b;
}

std::string label_of(const TestBlock& b) {
  if (b.what == "val_loss") return "val_loss, exps " + b.experiment;
  return "Exp. " + b.experiment + ", phase " + std::to_string(b.phase);
}

std::string f_text(const TestBlock& b) {
  const auto& o = b.omnibus;
  return "F(" + fixed(o.df1, 0) + ", " + fixed(o.df2, 3) + ") = " + fixed(o.F, 3) + ", " +
         format_p(o.p_value);
}

bool is_schedule(const std::string& group) {
  return metrics::parse_schedule_name(group).has_value();
}

bool is_reported_pair(const TestBlock& b, const stats::Comparison& c) {
  // Markers: the paper reports the six MIW-vs-WSk rows of the 21 (Holm across all 21), and
  // the prediction error is reported alike; with the schedules, the pairs with a schedule.
  if (b.what == "schedules") return is_schedule(c.group1) || is_schedule(c.group2);
  return b.what == "val_loss" || c.group1 == "MIW";
}

bool has_baseline(const TestBlock& b) { return b.what == "markers" || b.what == "schedules"; }

// LaTeX text: a condition name's underscores escaped.
std::string tex(const std::string& s) {
  std::string t;
  for (char ch : s) {
    if (ch == '_') t += '\\';
    t += ch;
  }
  return t;
}

std::string tests_csv(const Analysis& a) {
  std::string s =
      "what,experiment,phase,baseline,tr,alpha,groups,F,df1,df2,p_value,significant,posthoc,note\n";
  auto row = [&](const TestBlock& b) {
    s += b.what + ",\"" + b.experiment + "\"," + std::to_string(b.phase) + "," +
         (has_baseline(b) ? num(b.baseline) : "") + "," + num(a.options.tr) + "," +
         num(a.options.alpha) + "," + std::to_string(b.groups.size()) + ",";
    if (b.tested)
      s += num(b.omnibus.F) + "," + num(b.omnibus.df1) + "," + num(b.omnibus.df2) + "," +
           num(b.omnibus.p_value) + "," + (b.significant ? "1" : "0") + "," +
           (b.posthoc_done ? "1" : "0") + ",\"" + b.posthoc_skipped + "\"\n";
    else
      s += ",,,,,0,\"" + b.skipped + "\"\n";
  };
  for (const auto& b : a.markers) row(b);
  for (const auto& b : a.prediction) row(b);
  for (const auto& b : a.val_loss) row(b);
  for (const auto& b : a.schedules) row(b);
  return s;
}

std::string groups_csv(const Analysis& a) {
  std::string s = "what,experiment,phase,group,n,mean,sd,trimmed_mean,tr\n";
  auto rows = [&](const TestBlock& b) {
    for (const auto& g : b.groups)
      s += b.what + ",\"" + b.experiment + "\"," + std::to_string(b.phase) + "," + g.label + "," +
           std::to_string(g.n) + "," + num(g.mean) + "," + num(g.sd) + "," + num(g.trimmed_mean) +
           "," + num(a.options.tr) + "\n";
  };
  for (const auto& b : a.markers) rows(b);
  for (const auto& b : a.prediction) rows(b);
  for (const auto& b : a.val_loss) rows(b);
  for (const auto& b : a.schedules) rows(b);
  return s;
}

std::string posthoc_csv(const Analysis& a) {
  std::string s =
      "what,experiment,phase,group1,group2,psihat,se,df,ci_lower,ci_upper,p_value,p_holm,mark,"
      "reported,n_pairs,tr\n";
  auto rows = [&](const TestBlock& b) {
    if (!b.posthoc_done) return;
    for (const auto& c : b.posthoc.comparisons)
      s += b.what + ",\"" + b.experiment + "\"," + std::to_string(b.phase) + "," + c.group1 + "," +
           c.group2 + "," + num(c.psihat) + "," + num(c.se) + "," + num(c.df) + "," +
           num(c.ci_lower) + "," + num(c.ci_upper) + "," + num(c.p_value) + "," +
           num(c.p_adjusted) + "," + significance_mark(c.p_adjusted) + "," +
           (is_reported_pair(b, c) ? "1" : "0") + "," +
           std::to_string(b.posthoc.comparisons.size()) + "," + num(a.options.tr) + "\n";
  };
  for (const auto& b : a.markers) rows(b);
  for (const auto& b : a.prediction) rows(b);
  for (const auto& b : a.val_loss) rows(b);
  for (const auto& b : a.schedules) rows(b);
  return s;
}

// A marks table's row: its label and the pair whose mark it shows.
struct MarkRow {
  std::string label, a, b;
};

// The paper's rows: "Model vs WSk".
std::vector<MarkRow> paper_rows() {
  std::vector<MarkRow> rows;
  for (int k = 0; k <= 5; ++k) {
    const std::string ws = "WS" + std::to_string(k);
    rows.push_back({"Model vs " + ws, "MIW", ws});
  }
  return rows;
}

// The schedules' rows: each schedule against each group before it in the blocks (MIW, the
// WS sets and the schedules before it).
std::vector<MarkRow> schedule_rows(const std::vector<const TestBlock*>& blocks) {
  std::vector<std::string> groups;
  for (const TestBlock* b : blocks)
    for (const GroupStats& g : b->groups)
      if (std::find(groups.begin(), groups.end(), g.label) == groups.end())
        groups.push_back(g.label);
  std::vector<MarkRow> rows;
  for (std::size_t j = 0; j < groups.size(); ++j)
    for (std::size_t i = 0; is_schedule(groups[j]) && i < j; ++i)
      rows.push_back({tex(groups[j]) + " vs " + tex(groups[i]), groups[j], groups[i]});
  return rows;
}

enum class Columns { Experiment, Phase, Both };

std::string column_label(const TestBlock& b, Columns by) {
  const std::string phase = "Ph.~" + std::to_string(b.phase), exp = "Exp.~" + b.experiment;
  return by == Columns::Phase ? phase : by == Columns::Experiment ? exp : exp + " " + phase;
}

// `rows` (the paper's "Model vs WSk"), one column per tested block whose omnibus test was
// significant (the paper leaves out the phases without post-hoc comparisons); cells are
// significance marks of the Holm-adjusted p across all pairs (21 for the paper's seven).
std::string marks_table(const Analysis& a, const std::vector<const TestBlock*>& blocks,
                        const std::string& caption, const std::string& label, Columns by,
                        const std::vector<MarkRow>& rows = paper_rows()) {
  std::vector<const TestBlock*> cols;
  std::string omitted;
  for (const TestBlock* b : blocks) {
    if (b->posthoc_done)
      cols.push_back(b);
    else
      omitted +=
          std::string(omitted.empty() ? "" : "; ") + column_label(*b, by) + " (" +
          (b->tested ? (b->significant ? b->posthoc_skipped : f_text(*b) + ", n.s.") : b->skipped) +
          ")";
  }
  std::string s = "% efference analyse: tr = " + shortg(a.options.tr) +
                  ", alpha = " + shortg(a.options.alpha) +
                  "\n\\begin{table}[t]\n\\centering\n\\begin{tabular}{l";
  for (std::size_t i = 0; i < cols.size(); ++i) s += "c";
  s += "}\n\\toprule\n";
  for (const TestBlock* b : cols) s += " & " + column_label(*b, by);
  s += " \\\\\n\\midrule\n";
  s += "$F$";
  for (const TestBlock* b : cols)
    s += " & $F(" + fixed(b->omnibus.df1, 0) + ", " + fixed(b->omnibus.df2, 1) +
         ") = " + fixed(b->omnibus.F, 2) + "$" + significance_mark(b->omnibus.p_value);
  s += " \\\\\n\\midrule\n";
  for (const MarkRow& r : rows) {
    s += r.label;
    for (const TestBlock* b : cols) {
      std::string cell = "--";
      for (const auto& c : b->posthoc.comparisons)
        if ((c.group1 == r.a && c.group2 == r.b) || (c.group1 == r.b && c.group2 == r.a))
          cell = significance_mark(c.p_adjusted);
      s += " & " + cell;
    }
    s += " \\\\\n";
  }
  s += "\\bottomrule\n\\end{tabular}\n\\caption{" + caption + " Welch's test on trimmed means (" +
       fixed(100 * a.options.tr, 0) +
       "\\% trimming); post-hoc comparisons with Holm's correction across all pairs. "
       "n.s.: $p \\ge .05$; *: $p < .05$; **: $p < .01$; ***: $p < .001$.";
  if (!omitted.empty()) s += " Not shown: " + omitted + ".";
  s += "}\n\\label{" + label + "}\n\\end{table}\n";
  return s;
}

std::string val_loss_table(const Analysis& a) {
  std::string s = "% efference analyse: tr = " + shortg(a.options.tr) +
                  ", alpha = " + shortg(a.options.alpha) +
                  "\n\\begin{table}[t]\n\\centering\n\\begin{tabular}{llll}\n\\toprule\n"
                  "Comparison & Test & $p$ (Holm) & \\\\\n\\midrule\n";
  for (const TestBlock& b : a.val_loss) {
    s += "Exps " + b.experiment + " & " + (b.tested ? "$" + f_text(b) + "$" : b.skipped) + " & & " +
         (b.tested ? significance_mark(b.omnibus.p_value) : "") + " \\\\\n";
    if (b.posthoc_done && b.posthoc.comparisons.size() > 1)
      for (const auto& c : b.posthoc.comparisons)
        s += "\\quad " + c.group1 + " vs " + c.group2 + " & $\\hat\\psi = " + short_num(c.psihat) +
             "$ & $" + format_p(c.p_adjusted) + "$ & " + significance_mark(c.p_adjusted) +
             " \\\\\n";
  }
  s += "\\bottomrule\n\\end{tabular}\n\\caption{Validation loss across experiments. Welch's "
       "test on trimmed means (" +
       fixed(100 * a.options.tr, 0) +
       "\\% trimming); post-hoc comparisons with Holm's correction.}\n"
       "\\label{tab:val_loss}\n\\end{table}\n";
  return s;
}

std::vector<const TestBlock*> select(const std::vector<TestBlock>& blocks,
                                     const std::vector<std::string>& exps) {
  std::vector<const TestBlock*> out;
  for (const std::string& e : exps)
    for (const TestBlock& b : blocks)
      if (b.experiment == e) out.push_back(&b);
  return out;
}

}  // namespace

std::string summary_text(const Analysis& a) {
  std::string s =
      "efference analyse: Welch's test = t1way on trimmed means (tr = " + shortg(a.options.tr) +
      "), post-hoc = lincon with Holm across all pairs, alpha = " + shortg(a.options.alpha) +
      ". M, SD: plain mean and SD of the values.\n\n";
  auto block = [&](const TestBlock& b) {
    s += label_of(b);
    if (b.what == "markers") s += " (markers minus raw baseline " + short_num(b.baseline) + ")";
    if (b.what == "schedules")
      s += " (markers minus raw baseline " + short_num(b.baseline) + ", with the schedules)";
    if (b.what == "val_main") s += " (each condition's prediction error, val_main)";
    s += ": ";
    if (!b.tested) {
      s += "not tested (" + b.skipped + ")\n";
      return;
    }
    s += f_text(b);
    for (const auto& g : b.groups)
      s += "; " + g.label + " M = " + short_num(g.mean) + ", SD = " + short_num(g.sd);
    s += "\n";
    if (!b.significant) {
      s += "  not significant: no post-hoc comparisons\n";
    } else if (!b.posthoc_done) {
      s += "  post-hoc comparisons failed: " + b.posthoc_skipped + "\n";
    } else {
      s += "  post-hoc (Holm across " + std::to_string(b.posthoc.comparisons.size()) + " pairs):";
      for (const auto& c : b.posthoc.comparisons)
        if (is_reported_pair(b, c))
          s += " " + c.group1 + " vs " + c.group2 + " " + format_p(c.p_adjusted) + " " +
               significance_mark(c.p_adjusted) + ";";
      s.back() = '\n';
    }
  };
  for (const auto& b : a.markers) block(b);
  for (const auto& b : a.prediction) block(b);
  for (const auto& b : a.val_loss) block(b);
  for (const auto& b : a.schedules) block(b);
  if (!a.dead_runs.empty()) {
    s += "\nRuns whose output predicts no flow at the end (main_active = 0; dead output ReLU, "
         "losses = the zero predictor's, nothing attenuated):\n";
    for (const auto& d : a.dead_runs)
      s += "  exp " + d.experiment + " phase " + std::to_string(d.phase) + " run " +
           std::to_string(d.run) + ": dead in " + std::to_string(d.dead_epochs) + " of " +
           std::to_string(d.epochs) + " epochs\n";
  }
  if (!a.notes.empty()) {
    s += "\nSkipped:\n";
    for (const auto& n : a.notes) s += "  " + n + "\n";
  }
  return s;
}

std::vector<std::filesystem::path> write_tables(const Analysis& a,
                                                const std::filesystem::path& dir) {
  const auto t = dir / "tables";
  std::error_code ec;
  std::filesystem::create_directories(t, ec);
  if (ec) throw IoError("cannot create " + t.string() + ": " + ec.message());
  std::vector<std::filesystem::path> written;
  auto put = [&](const std::string& name, const std::string& content) {
    write_file_atomic(t / name, content);
    written.push_back(t / name);
  };
  put("tests.csv", tests_csv(a));
  put("groups.csv", groups_csv(a));
  put("posthoc.csv", posthoc_csv(a));
  put("summary.txt", summary_text(a));
  struct Tex {
    const char* file;
    std::vector<std::string> exps;
    const char* caption;
    const char* label;
    Columns by;
  };
  const Tex texs[] = {
      {"exp1_3_markers.tex",
       {"1", "2", "3"},
       "Comparisons of means of object detection in experiments 1, 2 and 3.",
       "tab:exp1_3",
       Columns::Experiment},
      {"table3_exp4.tex",
       {"4"},
       "Comparisons of means of object detection with DS1 as test set in experiment 4 (Ph.: "
       "phase).",
       "tab:exp4",
       Columns::Phase},
      {"table4_exp5.tex",
       {"5"},
       "Comparisons of means of object detection with DS3 as test set in experiment 5 (Ph.: "
       "phase).",
       "tab:exp5",
       Columns::Phase},
      {"table5_exp6_7.tex",
       {"6", "7"},
       "Comparisons of means of object detection in experiments 6 and 7.",
       "tab:exp6_7",
       Columns::Experiment},
  };
  for (const Tex& x : texs) {
    const auto blocks = select(a.markers, x.exps);
    if (!blocks.empty()) put(x.file, marks_table(a, blocks, x.caption, x.label, x.by));
    // The same comparison over each condition's prediction error, beside it.
    const auto errors = select(a.prediction, x.exps);
    const std::string file = x.file;
    if (!errors.empty())
      put(file.substr(0, file.size() - 4) + "_val_main.tex",
          marks_table(a, errors,
                      std::string("Prediction error (val\\_main) per condition: ") + x.caption,
                      std::string(x.label) + "_val_main", x.by));
  }
  if (!a.schedules.empty()) {
    std::vector<const TestBlock*> blocks;
    for (const TestBlock& b : a.schedules) blocks.push_back(&b);
    put("schedules_markers.tex",
        marks_table(a, blocks,
                    "Comparisons of means of object detection with time-varying weights "
                    "(ramp: from the first set to the second over each test sequence; switch: "
                    "the second set where the model's MIW mask covers more of the frame than "
                    "the switch share) beside the learned and the fixed weights.",
                    "tab:schedules", Columns::Both, schedule_rows(blocks)));
  }
  if (!a.val_loss.empty()) put("val_loss.tex", val_loss_table(a));
  return written;
}

}  // namespace efference::report
