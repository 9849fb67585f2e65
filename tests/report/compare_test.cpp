// efference compare on synthetic metrics: our numbers are analyse's, `holds` follows the
// significance and the stated direction, absent and untested blocks are marked, the three
// files are the same bytes on a re-run and replace the output directory as a whole; and
// on analysis/paper.toml the rows flagged are exactly the paper's inconsistent values.
#pragma GCC diagnostic ignored \
    "-Wrestrict"  // GCC 12 false positive in string operator+ (bug 105329)
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include "common/scratch.hpp"
#include "core/error.hpp"
#include "report/compare.hpp"
#include "synthetic_metrics.hpp"

namespace efference::report {
namespace {

namespace fs = std::filesystem;

// Numbers shaped like the paper's, for the synthetic file's exps 1, 4, 5, 6 and val_loss.
const char* kNumbers = R"(alpha = 0.05
[[test]]
where = "exp1 text"
what = "markers"
experiment = "1"
F = "9.652"
df1 = "6"
df2 = "245.343"
p = "< 0.0001"
  [[test.group]]
  where = "exp1 text"
  name = "MIW"
  M = "0.434"
  SD = "0.222"
  [[test.group]]
  where = "exp1 text"
  name = "WS5"
  M = "0.276"
  SD = "0.169"
  [[test.pair]]
  where = "exp1 text"
  a = "MIW"
  b = "WS5"
  significant = true
  larger = "MIW"
  [[test.pair]]
  where = "exp1 table"
  a = "MIW"
  b = "WS0"
  mark = "*"
  [[test.pair]]
  where = "exp1 table"
  a = "MIW"
  b = "WS1"
  mark = "n.s."
[[test]]
where = "exp4 ph1"
what = "markers"
experiment = "4"
phase = 1
F = "32.390"
df1 = "6"
df2 = "242.956"
p = "< 0.0001"
[[test]]
where = "exp5 ph2"
what = "markers"
experiment = "5"
phase = 2
F = "2.804"
df1 = "6"
df2 = "245.274"
p = "< 0.0001"
[[test]]
where = "exp6 text"
what = "markers"
experiment = "6"
F = "4.372"
df1 = "6"
df2 = "241.557"
p = "0.0003"
  [[test.pair]]
  where = "exp6 text"
  a = "MIW"
  b = "WS2"
  p = "0.51"
[[test]]
where = "val text"
what = "val_loss"
experiment = "1,2,3"
F = "3846.481"
df1 = "2"
df2 = "145.438"
p = "< 0.0001"
  [[test.group]]
  where = "val text"
  name = "exp2"
  M = "8.31e-05"
  [[test.pair]]
  where = "val text"
  a = "exp1"
  b = "exp2"
  p = "< 0.0001"
  larger = "exp2"
  [[test.pair]]
  where = "val text"
  a = "exp2"
  b = "exp3"
  p = "< 0.0001"
  larger = "exp2"
)";

const SideBySideRow& row(const SideBySide& s, const std::string& where, const std::string& item,
                         const std::string& quantity) {
  for (const auto& r : s.rows)
    if (r.where == where && r.item == item && r.quantity == quantity) return r;
  static const SideBySideRow none;
  ADD_FAILURE() << "no row " << where << " / " << item << " / " << quantity;
  return none;
}

std::string fixed(double v, int d) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", d, v);
  return b;
}

struct Fixture {
  Analysis a = analyse(metrics::parse_csv(testing::synthetic_metrics(), "s"), {0.1, 0.05});
  PaperNumbers n = parse_paper_numbers(kNumbers, "dir/numbers.toml");
  SideBySide s = compare(n, a, {"exp1/metrics.csv"});
  const TestBlock* block(const std::string& e, int phase) const {
    for (const auto& b : a.markers)
      if (b.experiment == e && b.phase == phase) return &b;
    return nullptr;
  }
};

TEST(Compare, OursAreAnalysesNumbers) {
  const Fixture f;
  const TestBlock* e1 = f.block("1", 0);
  ASSERT_TRUE(e1 && e1->tested && e1->posthoc_done);
  EXPECT_EQ(row(f.s, "exp1 text", "omnibus", "F").ours, fixed(e1->omnibus.F, 3));
  EXPECT_EQ(row(f.s, "exp1 text", "omnibus", "df2").ours, fixed(e1->omnibus.df2, 3));
  EXPECT_EQ(row(f.s, "exp1 text", "omnibus", "df1").ours, "6");
  EXPECT_EQ(row(f.s, "exp1 text", "MIW", "M").ours, fixed(e1->groups[0].mean, 3));
  EXPECT_EQ(row(f.s, "exp1 text", "MIW", "SD").ours, fixed(e1->groups[0].sd, 3));
  EXPECT_EQ(row(f.s, "val text", "exp2", "M").paper, "8.31e-05");
  char b[32];
  std::snprintf(b, sizeof b, "%.2e", f.a.val_loss[0].groups[1].mean);
  EXPECT_EQ(row(f.s, "val text", "exp2", "M").ours, b);
  EXPECT_EQ(f.s.paper_name, "numbers.toml");  // no directory: the same bytes from anywhere
}

TEST(Compare, HoldsFollowsSignificanceAndDirection) {
  const Fixture f;
  // exp 1: significant, MIW's gain positive, WS5 below MIW (as built), WS0 and WS1 like MIW.
  EXPECT_EQ(row(f.s, "exp1 text", "omnibus", "F").holds, "yes");
  EXPECT_EQ(row(f.s, "exp1 text", "omnibus", "p").holds, "yes");
  EXPECT_EQ(row(f.s, "exp1 text", "omnibus", "df2").holds, "-");
  EXPECT_EQ(row(f.s, "exp1 text", "MIW", "M").holds, "yes");
  EXPECT_EQ(row(f.s, "exp1 text", "WS5", "M").holds, "yes");
  EXPECT_EQ(row(f.s, "exp1 text", "WS5", "SD").holds, "-");
  const SideBySideRow& ws5 = row(f.s, "exp1 text", "MIW vs WS5", "claim");
  EXPECT_EQ(ws5.holds, "yes");
  EXPECT_EQ(ws5.ours, "significant, MIW larger");
  const SideBySideRow& ws0 = row(f.s, "exp1 table", "MIW vs WS0", "mark");  // ours: n.s.
  EXPECT_EQ(ws0.ours, "n.s.");
  EXPECT_EQ(ws0.holds, "no");
  EXPECT_EQ(row(f.s, "exp1 table", "MIW vs WS1", "mark").holds, "yes");
  // val_loss: exp2 above exp1 holds; "exp2 above exp3" is significant the other way.
  EXPECT_EQ(row(f.s, "val text", "exp1 vs exp2", "p").holds, "yes");
  const SideBySideRow& wrong = row(f.s, "val text", "exp2 vs exp3", "p");
  EXPECT_EQ(wrong.holds, "no");
  EXPECT_EQ(wrong.ours, "< 0.0001, exp3 larger");
  // exp 6: our conditions are identical, so no difference and no post-hoc comparisons.
  EXPECT_EQ(row(f.s, "exp6 text", "omnibus", "p").holds, "no");
  const SideBySideRow& e6 = row(f.s, "exp6 text", "MIW vs WS2", "p");
  EXPECT_EQ(e6.holds, "yes");  // the paper's p = 0.51 is not significant either
  EXPECT_NE(e6.note.find("our omnibus test is not significant"), std::string::npos) << e6.note;
}

TEST(Compare, AbsentAndUntestedBlocks) {
  const Fixture f;
  for (const char* q : {"F", "df1", "df2", "p"}) {
    const SideBySideRow& untested = row(f.s, "exp4 ph1", "omnibus", q);
    EXPECT_EQ(untested.ours, "-");
    EXPECT_EQ(untested.holds, "-");
    EXPECT_NE(untested.note.find("not tested: group WS3 has fewer than 2 values"),
              std::string::npos)
        << untested.note;
    const SideBySideRow& absent = row(f.s, "exp5 ph2", "omnibus", q);
    EXPECT_EQ(absent.ours, "-");
    EXPECT_EQ(absent.holds, "-");
    EXPECT_NE(absent.note.find("not in the reproduction"), std::string::npos);
  }
  // The self-consistency flag does not depend on the reproduction.
  EXPECT_EQ(row(f.s, "exp5 ph2", "omnibus", "p").consistent, "no");
  EXPECT_EQ(row(f.s, "exp1 text", "omnibus", "p").consistent, "yes");
  EXPECT_EQ(row(f.s, "exp1 text", "omnibus", "F").consistent, "-");
  EXPECT_TRUE(row(f.s, "exp4 ph1", "omnibus", "F").phased);
  EXPECT_FALSE(row(f.s, "exp1 text", "omnibus", "F").phased);
}

TEST(Compare, OnThePaperFlagsExactlyItsInconsistentValues) {
  const PaperNumbers n =
      read_paper_numbers(std::string(EFFERENCE_SOURCE_DIR) + "/analysis/paper.toml");
  const SideBySide s = compare(n, Analysis{}, {});
  const auto bad = inconsistent_rows(s);
  ASSERT_EQ(bad.size(), 2u);
  EXPECT_EQ(bad[0]->experiment, "4");
  EXPECT_EQ(bad[0]->phase, 0);
  EXPECT_EQ(bad[0]->paper, "0.009");
  EXPECT_NE(bad[0]->note.find("recomputed p = 0.00694"), std::string::npos) << bad[0]->note;
  EXPECT_EQ(bad[1]->experiment, "5");
  EXPECT_EQ(bad[1]->phase, 2);
  EXPECT_EQ(bad[1]->paper, "< 0.0001");
  EXPECT_NE(bad[1]->note.find("recomputed p = 0.0117"), std::string::npos) << bad[1]->note;
  // Nothing of ours: every row says so, none claims to hold.
  for (const auto& r : s.rows) EXPECT_EQ(r.holds, "-") << r.where << " " << r.item;
}

TEST(Compare, FormatsEscapeAndCountRows) {
  const Fixture f;
  const std::string md = side_by_side_markdown(f.s);
  EXPECT_NE(md.find("| exp1 table | exp 1 markers | MIW vs WS0 | mark | \\* | n.s. | no |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("## The paper against itself"), std::string::npos);
  const std::string csv = side_by_side_csv(f.s);
  EXPECT_EQ(csv.rfind("where,what,experiment,phase,item,quantity,paper,ours,holds,consistent,"
                      "note\n",
                      0),
            0u);
  EXPECT_NE(csv.find(",val_loss,\"1,2,3\",0,exp1 vs exp2,p,\"< 0.0001, exp2 larger\","),
            std::string::npos)
      << csv;
  const std::string tex = side_by_side_latex(f.s);
  EXPECT_NE(tex.find("val\\_loss, exps 1,2,3"), std::string::npos);
  EXPECT_NE(tex.find("$<$ 0.0001"), std::string::npos);
  EXPECT_EQ(tex.find("< 0.0001"), std::string::npos);
  const RowCounts c = count_rows(f.s);
  EXPECT_EQ(c.holds + c.fails + c.not_a_finding, static_cast<int>(f.s.rows.size()));
  EXPECT_EQ(c.inconsistent, 1);  // exp 5 ph 2's p; exp 6's p = 0.0003 follows
  EXPECT_GE(c.fails, 3);
}

TEST(CompareReproduction, FindsTheFilesInNameOrder) {
  efference::testing::TempDir t("efference-report", "find");
  for (const char* d : {"exp10", "exp2", "exp1", "notes"}) fs::create_directories(t.path / d);
  for (const char* d : {"exp10", "exp2", "exp1"}) std::ofstream(t.path / d / "metrics.csv") << "";
  const auto files = find_metrics_files(t.path);
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0], t.path / "exp1" / "metrics.csv");
  EXPECT_EQ(files[1], t.path / "exp2" / "metrics.csv");
  EXPECT_EQ(files[2], t.path / "exp10" / "metrics.csv");
  EXPECT_THROW(find_metrics_files(t.path / "notes"), InputError);
  EXPECT_THROW(find_metrics_files(t.path / "missing"), InputError);
}

// A reproduction's OUT holds data/ and other folders without metrics. Listed after the
// experiments, such a folder once left its probe's ENOENT behind as a listing error
// ("cannot list OUT"), depending on the file system's order: with 15 of 16 folders
// without metrics, that order is almost surely hit.
TEST(CompareReproduction, FoldersWithoutMetricsAreSkippedInAnyOrder) {
  efference::testing::TempDir t("efference-report", "skip");
  fs::create_directories(t.path / "exp5");
  std::ofstream(t.path / "exp5" / "metrics.csv") << "";
  for (int i = 0; i < 15; ++i) fs::create_directories(t.path / ("data" + std::to_string(i)));
  const auto files = find_metrics_files(t.path);
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0], t.path / "exp5" / "metrics.csv");
}

TEST(CompareReproduction, SameBytesOnRerunAndTheOutputReplacedWhole) {
  efference::testing::TempDir t("efference-report", "atomic");
  testing::write_synthetic_reproduction(t.path / "repro");
  std::ofstream(t.path / "numbers.toml") << kNumbers;
  const fs::path out = t.path / "out";
  fs::create_directories(out / "figures");
  std::ofstream(out / "figures" / "stale.png") << "from an older comparison";
  CompareOptions o;
  o.figures = false;
  const CompareOutcome r1 = compare_reproduction(t.path / "repro", t.path / "numbers.toml", out, o);
  ASSERT_EQ(r1.written.size(), 7u);  // compare.*, findings.* and report.html
  EXPECT_FALSE(fs::exists(out / "figures"));
  EXPECT_EQ(r1.table.inputs,
            (std::vector<std::string>{"exp1/metrics.csv", "exp2/metrics.csv", "exp3/metrics.csv",
                                      "exp4/metrics.csv", "exp6/metrics.csv"}));
  std::map<std::string, std::string> first;
  for (const auto& f : r1.written) first[f.filename().string()] = testing::slurp(f);
  EXPECT_EQ(first["compare.md"], side_by_side_markdown(r1.table));
  EXPECT_EQ(first["findings.md"], findings_markdown(r1.findings));
  compare_reproduction(t.path / "repro", t.path / "numbers.toml", out, o);
  for (const auto& [name, bytes] : first) EXPECT_EQ(testing::slurp(out / name), bytes) << name;
  int entries = 0;
  for (const auto& e : fs::directory_iterator(t.path)) {
    ++entries;
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
  EXPECT_EQ(entries, 3);  // repro, numbers.toml, out
  // A bad numbers file leaves the previous comparison in place.
  std::ofstream(t.path / "bad.toml") << "alpha = 0.05\n[[test]]\nwhere = 1\n";
  EXPECT_THROW(compare_reproduction(t.path / "repro", t.path / "bad.toml", out, o), ConfigError);
  EXPECT_EQ(testing::slurp(out / "compare.csv"), first["compare.csv"]);
  // A folder holding files compare does not write is not an earlier comparison: refused.
  std::ofstream(out / "notes.txt") << "mine";
  EXPECT_THROW(compare_reproduction(t.path / "repro", t.path / "numbers.toml", out, o), UsageError);
  EXPECT_EQ(testing::slurp(out / "notes.txt"), "mine");
}

}  // namespace
}  // namespace efference::report
