// The side-by-side table as Markdown (to read), CSV (to process) and LaTeX (longtable, to
// typeset). Nothing here depends on time or place, so a re-run writes the same bytes.
// GCC 12 reports a false -Wrestrict in std::string operator+ at -O3 (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"
#include <string>

#include "report/cells.hpp"
#include "report/compare.hpp"

namespace efference::report {
namespace {

std::string test_label(const SideBySideRow& r) {
  if (r.what == "val_loss") return "val_loss, exps " + r.experiment;
  return "exp " + r.experiment + (r.phased ? " ph " + std::to_string(r.phase) : "") + " markers";
}

std::string inputs_text(const SideBySide& s) {
  std::string t;
  for (const auto& i : s.inputs) t += (t.empty() ? "" : ", ") + i;
  return t;
}

std::string method_text(const SideBySide& s) {
  return "tests as `efference analyse` runs them: Welch's test = t1way on trimmed means (tr = " +
         shortg(s.options.tr) +
         "), post-hoc = lincon with Holm across all pairs; alpha = " + shortg(s.alpha);
}

}  // namespace

std::string side_by_side_markdown(const SideBySide& s) {
  const RowCounts c = count_rows(s);
  std::string m = "# The paper beside the reproduction\n\n";
  m += "Paper: `" + s.paper_name + "` (config hash " + s.paper_hash +
       "). Reproduction: " + inputs_text(s) + ". Ours: " + method_text(s) + ".\n\n";
  m += "One row per number the paper prints. `holds`: **yes** when the reproduction has the "
       "paper's significance at alpha " +
       shortg(s.alpha) +
       " and, where the paper states which group is larger in a significant difference, the "
       "same direction; for MIW's M, the same sign of the gain over the raw baseline; another "
       "group's M carries the finding of its comparison with MIW (or with the first "
       "experiment). **-** for numbers that are no finding (df, SD) and numbers the "
       "reproduction lacks. `consistent`: whether the printed number agrees with the paper's "
       "other numbers (a p recomputed from its F and df, allowing each the rounding of its "
       "last digit; the text against the tables); **-** where there is nothing to check it "
       "against.\n\n";
  m += std::to_string(s.rows.size()) + " rows: holds " + std::to_string(c.holds) + " yes, " +
       std::to_string(c.fails) + " no, " + std::to_string(c.not_a_finding) + " -; " +
       std::to_string(c.inconsistent) +
       " printed values do not follow from the paper's own numbers.\n\n";
  m += "| where in the paper | test | item | quantity | paper | ours | holds | consistent | note "
       "|\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : s.rows)
    m += "| " + md_cell(r.where) + " | " + md_cell(test_label(r)) + " | " + md_cell(r.item) +
         " | " + r.quantity + " | " + md_cell(r.paper) + " | " + md_cell(r.ours) + " | " + r.holds +
         " | " + r.consistent + " | " + md_cell(r.note) + " |\n";
  m += "\n## The paper against itself\n\n";
  const auto bad = inconsistent_rows(s);
  if (bad.empty()) m += "Every checkable printed value follows from the paper's other numbers.\n";
  for (const SideBySideRow* r : bad)
    m += "- " + md_cell(test_label(*r)) + ", " + md_cell(r->item) + " " + r->quantity +
         ": printed " + md_cell(r->paper) + " (" + md_cell(r->where) + "): " + md_cell(r->note) +
         "\n";
  return m;
}

std::string side_by_side_csv(const SideBySide& s) {
  std::string t = "where,what,experiment,phase,item,quantity,paper,ours,holds,consistent,note\n";
  for (const auto& r : s.rows)
    t += csv_cell(r.where) + "," + r.what + "," + csv_cell(r.experiment) + "," +
         std::to_string(r.phase) + "," + csv_cell(r.item) + "," + r.quantity + "," +
         csv_cell(r.paper) + "," + csv_cell(r.ours) + "," + r.holds + "," + r.consistent + "," +
         csv_cell(r.note) + "\n";
  return t;
}

std::string side_by_side_latex(const SideBySide& s) {
  std::string t = "% efference compare: " + s.paper_name + " (config hash " + s.paper_hash +
                  ") beside " + inputs_text(s) + "\n% " + method_text(s) +
                  "\n% needs \\usepackage{booktabs,longtable}\n";
  t += "\\begin{footnotesize}\n\\begin{longtable}{p{3.4cm}llllllp{4.2cm}}\n"
       "\\caption{The paper's numbers beside the reproduction's. Holds: the same significance "
       "at $\\alpha = " +
       shortg(s.alpha) +
       "$ and, where the paper states it, the same direction. Cons.: the printed value agrees "
       "with the paper's other numbers.}\\label{tab:compare}\\\\\n\\toprule\n"
       "Where & Test & Item & Qty & Paper & Ours & Holds / cons. & Note \\\\\n\\midrule\n"
       "\\endfirsthead\n\\toprule\n"
       "Where & Test & Item & Qty & Paper & Ours & Holds / cons. & Note \\\\\n\\midrule\n"
       "\\endhead\n\\bottomrule\n\\endfoot\n";
  for (const auto& r : s.rows)
    t += tex_cell(r.where) + " & " + tex_cell(test_label(r)) + " & " + tex_cell(r.item) + " & " +
         tex_cell(r.quantity) + " & " + tex_cell(r.paper) + " & " + tex_cell(r.ours) + " & " +
         r.holds + " / " + r.consistent + " & " + tex_cell(r.note) + " \\\\\n";
  t += "\\end{longtable}\n\\end{footnotesize}\n";
  return t;
}

}  // namespace efference::report
