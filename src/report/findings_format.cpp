// The findings table as Markdown (to read: the tally first), CSV (to process) and LaTeX
// (longtable, to typeset). Nothing here depends on time or place: a re-run writes the same
// bytes.
// GCC 12 reports a false -Wrestrict in std::string operator+ at -O3 (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"
#include <string>

#include "report/cells.hpp"
#include "report/findings.hpp"

namespace efference::report {
namespace {

constexpr const char* kCsvHeader = "kind,where,test,item,paper,ours,direction,verdict,note\n";

std::string inputs_text(const Findings& f) {
  std::string t;
  for (const auto& i : f.inputs) t += (t.empty() ? "" : ", ") + i;
  return t;
}

std::string rules_text(const Findings& f) {
  const CeilingRule& c = f.ceiling;
  return "Verdicts: **holds**: the paper's significance at alpha " + shortg(f.alpha) +
         " and, where it gives one, its direction; **reversed**: the significance matches, the "
         "direction is the opposite; **does not hold**: the significance differs (a "
         "qualitative row: our effect is not significant at alpha); **ceiling**: a markers row "
         "each of whose conditions detects within " +
         shortg(c.margin) + " markers of the background's " + shortg(c.background) +
         " or masks at least " + shortg(c.mask_share) +
         " of the image (its own `main_masked` rows; without them, MIW's is the trainer's and "
         "the WS sets' are not measured), whatever the "
         "test says (the note gives the test's own verdict); **no data**: the reproduction lacks "
         "what the row needs. A pair's "
         "direction is the one the paper states, else the one its text implies "
         "(`implied` in the numbers file), else its printed means; where it gives none and "
         "ours has the WS set above MIW, the note says so. Ours: the tests of `efference "
         "analyse` (t1way, tr = " +
         shortg(f.options.tr) +
         "; lincon with Holm). Qualitative rows: a quantity per run (the mean over the epochs "
         "it covers), tested against 0 over runs: paired t test when both sides are the same "
         "models, else Welch's test.";
}

std::string tally_table(const Tally& t) {
  std::string m = "| kind | total |";
  std::string sep = "|---|---|";
  for (const Verdict v : kVerdicts) {
    m += std::string(" ") + to_string(v) + " |";
    sep += "---|";
  }
  m += "\n" + sep + "\n";
  for (std::size_t k = 0; k < std::size(kFindingKinds); ++k) {
    int total = 0;
    for (std::size_t v = 0; v < std::size(kVerdicts); ++v) total += t.by_kind[k][v];
    m += "| " + md_cell(to_string(kFindingKinds[k])) + " | " + std::to_string(total) + " |";
    for (std::size_t v = 0; v < std::size(kVerdicts); ++v)
      m += " " + std::to_string(t.by_kind[k][v]) + " |";
    m += "\n";
  }
  m += "| all | " + std::to_string(t.total) + " |";
  for (std::size_t v = 0; v < std::size(kVerdicts); ++v)
    m += " " + std::to_string(t.by_verdict[v]) + " |";
  return m + "\n";
}

}  // namespace

std::string findings_markdown(const Findings& f) {
  const Tally t = tally(f);
  std::string m = "# The paper's findings in the reproduction\n\n";
  m += "**" + tally_line(t) + ".**\n\n" + tally_table(t) + "\n";
  m += "Paper: `" + f.paper_name + "` (config hash " + f.paper_hash +
       "). Reproduction: " + inputs_text(f) +
       ". One row per claim of the paper: each omnibus "
       "test, each MIW-vs-WS pair (its text and table statements together), each "
       "validation-loss ordering, each qualitative claim measured on the metrics. " +
       rules_text(f) + " The per-number table is `compare.md`.\n\n";
  m += "| kind | test | item | paper | ours | direction | verdict | note | where in the paper "
       "|\n|---|---|---|---|---|---|---|---|---|\n";
  for (const Finding& r : f.rows)
    m += "| " + md_cell(to_string(r.kind)) + " | " + md_cell(r.test) + " | " + md_cell(r.item) +
         " | " + md_cell(r.paper) + " | " + md_cell(r.ours) + " | " + r.direction + " | **" +
         to_string(r.verdict) + "** | " + md_cell(r.note) + " | " + md_cell(r.where) + " |\n";
  return m;
}

std::string findings_csv(const Findings& f) {
  std::string t = kCsvHeader;
  for (const Finding& r : f.rows)
    t += csv_cell(to_string(r.kind)) + "," + csv_cell(r.where) + "," + csv_cell(r.test) + "," +
         csv_cell(r.item) + "," + csv_cell(r.paper) + "," + csv_cell(r.ours) + "," +
         csv_cell(r.direction) + "," + to_string(r.verdict) + "," + csv_cell(r.note) + "\n";
  return t;
}

std::string findings_latex(const Findings& f) {
  const Tally tl = tally(f);
  std::string t = "% efference compare: the findings of " + f.paper_name + " (config hash " +
                  f.paper_hash + ") in " + inputs_text(f) + "\n% " + tally_line(tl) +
                  "\n% needs \\usepackage{booktabs,longtable}\n";
  t += "\\begin{footnotesize}\n\\begin{longtable}{lp{2.2cm}p{2.6cm}p{3.6cm}p{3.6cm}lp{3cm}}\n"
       "\\caption{The paper's findings in the reproduction, one row per claim: " +
       tex_cell(tally_line(tl)) +
       ".}\\label{tab:findings}\\\\\n\\toprule\n"
       "Kind & Test & Item & Paper & Ours & Verdict & Note \\\\\n\\midrule\n"
       "\\endfirsthead\n\\toprule\n"
       "Kind & Test & Item & Paper & Ours & Verdict & Note \\\\\n\\midrule\n"
       "\\endhead\n\\bottomrule\n\\endfoot\n";
  for (const Finding& r : f.rows)
    t += tex_cell(to_string(r.kind)) + " & " + tex_cell(r.test) + " & " + tex_cell(r.item) + " & " +
         tex_cell(r.paper) + " & " + tex_cell(r.ours) + " & " + to_string(r.verdict) + " & " +
         tex_cell(r.note) + " \\\\\n";
  t += "\\end{longtable}\n\\end{footnotesize}\n";
  return t;
}

}  // namespace efference::report
