#pragma once
// The paper's findings, one row per claim, against the reproduction: each omnibus test, each
// MIW-vs-WS pair and each validation-loss ordering of analysis/paper.toml (a pair's text and
// table statements are one claim), and the paper's qualitative claims measured on the
// metrics (Figs. 4-8, exps. 6/7). Each row has one verdict. Written by `efference compare`
// beside the per-number table as OUT/findings.{md,csv,tex}.
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "markers/detector.hpp"
#include "report/paper_numbers.hpp"
#include "report/report.hpp"

namespace efference::report {

// holds          the paper's significance and, where it gives one, its direction
// reversed       the significance matches, the direction is the opposite
// does not hold  the significance differs (qualitative: our effect is not significant)
// ceiling        the row's conditions sit at the ceiling (CeilingRule), whatever the test says
// no data        the reproduction lacks what the row needs
enum class Verdict { Holds, Reversed, DoesNotHold, Ceiling, NoData };
inline constexpr Verdict kVerdicts[] = {Verdict::Holds, Verdict::Reversed, Verdict::DoesNotHold,
                                        Verdict::Ceiling, Verdict::NoData};
const char* to_string(Verdict v);

enum class FindingKind { Omnibus, Pair, ValLossOrder, Qualitative };
inline constexpr FindingKind kFindingKinds[] = {
    FindingKind::Omnibus, FindingKind::Pair, FindingKind::ValLossOrder, FindingKind::Qualitative};
const char* to_string(FindingKind k);  // omnibus, MIW vs WS, val_loss ordering, qualitative

// Where a pair's direction comes from: the paper's words ("outperformed"), what its text
// implies (paper.toml `implied`), its printed means, or nowhere.
inline constexpr const char* kDirectionStated = "stated";
inline constexpr const char* kDirectionImplied = "implied by the text";
inline constexpr const char* kDirectionMeans = "the paper's means";
inline constexpr const char* kDirectionNone = "none";

// A markers row is at the ceiling when each condition it compares is: it detects, on average,
// within `margin` of what the background shows (all nine boards: the background is the scene
// without arm and balls), or, for MIW, the model's attenuation mask covers at least
// `mask_share` of the image (`main_masked`: the learned weights' prediction; the WS sets'
// masks are not measured), so that it pastes the background over nearly the whole frame.
struct CeilingRule {
  double background = markers::kNumMarkers;
  double margin = 0.2;
  double mask_share = 0.9;
};

struct Finding {
  FindingKind kind = FindingKind::Omnibus;
  std::string where;      // in the paper
  std::string test;       // "exp 4 ph 2 markers", "val_loss, exps 1,2,3", "Fig. 4"
  std::string item;       // "omnibus", "MIW vs WS0", "exp1 < exp2", a measured quantity
  std::string paper;      // the claim as the paper makes it, with its numbers
  std::string ours;       // the reproduction's, with its numbers
  std::string direction;  // pairs and orderings: a kDirection*; "-" otherwise
  Verdict verdict = Verdict::NoData;
  std::string note;
  // Ours as one number, for a sweep's robustness figure: a pair's mean of the first minus
  // the second (markers above raw, or val_loss), an omnibus test's statistic; NaN otherwise.
  double effect = std::numeric_limits<double>::quiet_NaN();
};

// The per-frame visual weight and the arm's share of a test set, per run (written by
// `efference sequence`, read back by compare): the data of the Figs. 5/6 row.
struct FrameSeries {
  std::string run;     // its name in the row: "exp 1 run 0"
  std::string source;  // the file it was read from, as the row cites it
  std::vector<double> arm_share, visual;
};

struct Findings {
  std::string paper_name, paper_hash;
  std::vector<std::string> inputs;
  AnalyseOptions options;
  double alpha = 0.05;
  CeilingRule ceiling;
  std::vector<Finding> rows;
};

// The omnibus, pair and ordering rows of the numbers file, in its order.
std::vector<Finding> paper_findings(const PaperNumbers& paper, const Analysis& ours,
                                    const std::vector<MetricRow>& rows, const CeilingRule& c);
// The qualitative rows, measured on the metrics (and, for Figs. 5/6, on `frames`).
std::vector<Finding> qualitative_findings(const std::vector<MetricRow>& rows,
                                          const std::vector<FrameSeries>& frames, double alpha);

Findings findings(const PaperNumbers& paper, const Analysis& ours,
                  const std::vector<MetricRow>& rows, const std::vector<std::string>& inputs,
                  const std::vector<FrameSeries>& frames = {});

// Rows per verdict, overall and per kind ([kind][verdict], in kFindingKinds/kVerdicts order).
struct Tally {
  int total = 0;
  int by_verdict[std::size(kVerdicts)] = {};
  int by_kind[std::size(kFindingKinds)][std::size(kVerdicts)] = {};
};
Tally tally(const Findings& f);
// "86 findings: 30 holds, 3 reversed, 40 does not hold, 10 ceiling, 3 no data"
std::string tally_line(const Tally& t);

std::string findings_markdown(const Findings& f);
std::string findings_csv(const Findings& f);
std::string findings_latex(const Findings& f);

}  // namespace efference::report
