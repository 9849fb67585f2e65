// The findings table on synthetic metrics of known shape: each verdict where it must come
// (holds, reversed, does not hold, ceiling by count and by mask share, no data), a pair's
// statements merged into one row, the direction's source, the note on a WS set above MIW
// where the paper gives no direction, the tally, and the same bytes on a re-run.
#pragma GCC diagnostic ignored \
    "-Wrestrict"  // GCC 12 false positive in string operator+ (bug 105329)
#include "report/findings.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace efference::report {
namespace {

double wiggle(int i) { return std::sin(12.9898 * i + 4.1414 * std::sin(0.731 * i)); }

// Markers of one experiment and phase: raw at `raw`, every condition `raw + gain[c]`, with
// noise; 10 runs x 10 epochs; main_masked at `mask`.
void add_markers(std::vector<MetricRow>& rows, const std::string& e, int phase, double raw,
                 const std::vector<double>& gain, double mask, int& k) {
  const std::vector<std::string>& conds = metrics::condition_names();  // raw, MIW, WS0..WS5
  for (int r = 0; r < 10; ++r)
    for (int ep = 0; ep < 10; ++ep) {
      for (std::size_t c = 0; c < conds.size(); ++c)
        rows.push_back({e, phase, r, ep, conds[c], "markers",
                        raw + (c == 0 ? 0.0 : gain[c - 1]) + 0.05 * wiggle(++k)});
      rows.push_back({e, phase, r, ep, "-", "main_masked", mask});
    }
}

void add_loss(std::vector<MetricRow>& rows, const std::string& e, double v, int& k) {
  for (int r = 0; r < 10; ++r)
    for (int ep = 0; ep < 10; ++ep)
      rows.push_back({e, 0, r, ep, "-", "val_loss", v + 0.05 * v * wiggle(++k)});
}

// Exp 1: MIW above WS5 and below WS0 (both clearly), equal to WS1..WS4. Exp 6: every
// condition near 9 markers. Exp 7: a mask covering 95% of the image. Exp 5 absent.
std::vector<MetricRow> synthetic() {
  std::vector<MetricRow> rows;
  int k = 0;
  add_markers(rows, "1", 0, 7.0, {0.6, 1.0, 0.6, 0.6, 0.6, 0.6, 0.2}, 0.2, k);
  add_markers(rows, "6", 0, 8.0, {0.9, 0.95, 0.9, 0.9, 0.9, 0.9, 0.85}, 0.5, k);
  add_markers(rows, "7", 0, 5.0, {1.0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5}, 0.95, k);
  add_loss(rows, "1", 5e-5, k);
  add_loss(rows, "2", 8e-5, k);
  return rows;
}

const char* kNumbers = R"(alpha = 0.05
[[test]]
where = "exp1 text"
what = "markers"
experiment = "1"
F = "9.652"
df1 = "6"
df2 = "245.343"
p = "< 0.0001"
group = [
  { name = "MIW", M = "0.434", where = "exp1 text" },
  { name = "WS1", M = "0.5", where = "exp1 text" },
]
pair = [
  { a = "MIW", b = "WS5", significant = true, larger = "WS5", where = "exp1 text" },
  { a = "MIW", b = "WS5", mark = "***", where = "exp1 table" },
  { a = "MIW", b = "WS0", mark = "*", where = "exp1 table" },
  { a = "MIW", b = "WS1", mark = "*", where = "exp1 table" },
  { a = "MIW", b = "WS2", mark = "**", implied = "MIW", where = "exp1 table" },
  { a = "MIW", b = "WS3", mark = "n.s.", where = "exp1 table" },
]
[[test]]
where = "exp5 text"
what = "markers"
experiment = "5"
F = "1.0"
df1 = "6"
df2 = "245.0"
p = "0.46"
[[test]]
where = "exp6 text"
what = "markers"
experiment = "6"
F = "1.0"
df1 = "6"
df2 = "245.0"
p = "0.46"
pair = [{ a = "MIW", b = "WS0", mark = "n.s.", where = "exp6 table" }]
[[test]]
where = "exp7 text"
what = "markers"
experiment = "7"
F = "19.166"
df1 = "6"
df2 = "243.472"
p = "< 0.0001"
[[test]]
where = "val text"
what = "val_loss"
experiment = "1,2"
F = "100.0"
df1 = "1"
df2 = "100.0"
p = "< 0.0001"
pair = [{ a = "exp1", b = "exp2", p = "< 0.0001", larger = "exp1", where = "val text" }]
)";

struct Fixture {
  std::vector<MetricRow> rows = synthetic();
  Analysis a = analyse(rows, {0.1, 0.05});
  PaperNumbers n = parse_paper_numbers(kNumbers, "numbers.toml");
  Findings f = findings(n, a, rows, {"metrics.csv"});
  const Finding& row(const std::string& test, const std::string& item) const {
    for (const Finding& r : f.rows)
      if (r.test == test && r.item == item) return r;
    static const Finding none;
    ADD_FAILURE() << "no row " << test << " / " << item;
    return none;
  }
};

TEST(Findings, OmnibusVerdicts) {
  const Fixture x;
  EXPECT_EQ(x.row("exp 1 markers", "omnibus").verdict, Verdict::Holds);
  EXPECT_EQ(x.row("exp 1 markers", "omnibus").kind, FindingKind::Omnibus);
  EXPECT_EQ(x.row("exp 5 markers", "omnibus").verdict, Verdict::NoData);
  EXPECT_EQ(x.row("exp 5 markers", "omnibus").note, "not in the reproduction");
  // Exp 6: every condition within 0.2 of the background's nine markers.
  const Finding& c = x.row("exp 6 markers", "omnibus");
  EXPECT_EQ(c.verdict, Verdict::Ceiling);
  EXPECT_NE(c.note.find("against the background's 9 (within 0.2"), std::string::npos) << c.note;
  // Exp 7: significant in both. The model masks 95% of the image, which puts MIW at the
  // ceiling, but the WS sets detect 5.5 markers: the omnibus test stands.
  EXPECT_EQ(x.row("exp 7 markers", "omnibus").verdict, Verdict::Holds);
}

TEST(Findings, CeilingByMaskShare) {
  Fixture x;
  int k = 0;
  add_markers(x.rows, "4", 1, 8.0, {0.2, 0.95, 0.9, 0.9, 0.9, 0.9, 0.9}, 0.95, k);
  const std::string extra = R"(
[[test]]
where = "exp4 ph1"
what = "markers"
experiment = "4"
phase = 1
F = "32.390"
df1 = "6"
df2 = "242.956"
p = "< 0.0001"
pair = [{ a = "MIW", b = "WS0", mark = "***", larger = "MIW", where = "ph1 table" }]
)";
  const Findings f = findings(parse_paper_numbers(std::string(kNumbers) + extra, "n.toml"),
                              analyse(x.rows, {0.1, 0.05}), x.rows, {"metrics.csv"});
  const Finding* found = nullptr;
  for (const Finding& y : f.rows)
    if (y.test == "exp 4 ph 1 markers" && y.item == "MIW vs WS0") found = &y;
  ASSERT_NE(found, nullptr);
  const Finding& r = *found;
  // MIW detects 8.2 with a mask over 95% of the image; WS0 8.95: at the ceiling, whatever the
  // test says (WS0 above MIW: reversed, by the test alone).
  EXPECT_EQ(r.verdict, Verdict::Ceiling) << r.note;
  EXPECT_NE(r.note.find("MIW 8.20 (mask share 0.950)"), std::string::npos) << r.note;
  EXPECT_NE(r.note.find("the test alone: reversed"), std::string::npos) << r.note;
}

TEST(Findings, PairVerdictsAndDirections) {
  const Fixture x;
  // Two statements on MIW vs WS5 are one row; the paper says WS5 is larger, ours has MIW.
  const Finding& r = x.row("exp 1 markers", "MIW vs WS5");
  EXPECT_EQ(r.verdict, Verdict::Reversed);
  EXPECT_EQ(r.direction, std::string(kDirectionStated));
  EXPECT_EQ(r.where, "exp1 text; exp1 table");
  EXPECT_NE(r.ours.find("MIW larger"), std::string::npos) << r.ours;
  int n = 0;
  for (const Finding& y : x.f.rows) n += y.test == "exp 1 markers" && y.item == "MIW vs WS5";
  EXPECT_EQ(n, 1);
  // No direction in the paper, ours has WS0 above MIW: holds, and the note says so.
  const Finding& w0 = x.row("exp 1 markers", "MIW vs WS0");
  EXPECT_EQ(w0.verdict, Verdict::Holds);
  EXPECT_EQ(w0.direction, std::string(kDirectionNone));
  EXPECT_EQ(w0.note, "the paper gives no direction; ours has WS0 above MIW");
  // Significant in the paper, equal in ours.
  EXPECT_EQ(x.row("exp 1 markers", "MIW vs WS1").verdict, Verdict::DoesNotHold);
  EXPECT_EQ(x.row("exp 1 markers", "MIW vs WS1").direction, std::string(kDirectionMeans));
  EXPECT_EQ(x.row("exp 1 markers", "MIW vs WS2").direction, std::string(kDirectionImplied));
  EXPECT_EQ(x.row("exp 1 markers", "MIW vs WS3").verdict, Verdict::Holds);
  EXPECT_EQ(x.row("exp 6 markers", "MIW vs WS0").verdict, Verdict::Ceiling);
}

TEST(Findings, ValidationLossOrdering) {
  const Fixture x;
  const Finding& r = x.row("val_loss, exps 1,2", "exp1 vs exp2 (val_loss)");
  EXPECT_EQ(r.kind, FindingKind::ValLossOrder);
  EXPECT_EQ(r.verdict, Verdict::Reversed);  // the paper: exp1 higher; ours: exp2
}

TEST(Findings, TallyAndBytes) {
  const Fixture x;
  const Tally t = tally(x.f);
  EXPECT_EQ(t.total, static_cast<int>(x.f.rows.size()));
  int sum = 0;
  for (int v : t.by_verdict) sum += v;
  EXPECT_EQ(sum, t.total);
  EXPECT_GE(t.by_verdict[static_cast<int>(Verdict::Reversed)], 2);
  const std::string md = findings_markdown(x.f);
  EXPECT_EQ(md.find("# The paper's findings in the reproduction\n\n**" + tally_line(t)), 0u);
  EXPECT_EQ(md, findings_markdown(Fixture().f));
  const std::string csv = findings_csv(x.f);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "kind,where,test,item,paper,ours,direction,verdict,note");
  EXPECT_NE(csv.find(",reversed,"), std::string::npos);
  EXPECT_NE(findings_latex(x.f).find("\\label{tab:findings}"), std::string::npos);
}

TEST(Findings, ImpliedMustNameAGroupOfThePair) {
  const std::string bad = std::string(kNumbers).replace(
      std::string(kNumbers).find("implied = \"MIW\""), 15, "implied = \"WS4\"");
  EXPECT_THROW(parse_paper_numbers(bad, "numbers.toml"), ConfigError);
}

}  // namespace
}  // namespace efference::report
