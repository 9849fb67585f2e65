// analyse on a synthetic metrics file: the groups it builds (values minus the mean raw
// baseline), the tests it runs (recomputed here from the raw rows), what it skips and why,
// and the tables it writes.
#pragma GCC diagnostic ignored \
    "-Wrestrict"  // GCC 12 false positive in string operator+ (bug 105329)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/scratch.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "report/report.hpp"
#include "synthetic_metrics.hpp"

namespace efference::report {
namespace {

const TestBlock* find(const std::vector<TestBlock>& v, const std::string& e, int phase) {
  for (const auto& b : v)
    if (b.experiment == e && b.phase == phase) return &b;
  return nullptr;
}

// The exp 1 groups rebuilt from the rows independently of analyse().
std::vector<stats::Sample> exp1_groups(const std::vector<MetricRow>& rows) {
  double sum = 0;
  int n = 0;
  std::map<std::string, std::vector<double>> by;
  for (const auto& r : rows)
    if (r.experiment == "1" && r.metric == "markers") {
      if (r.condition == "raw") {
        sum += r.value;
        ++n;
      } else {
        by[r.condition].push_back(r.value);
      }
    }
  std::vector<stats::Sample> g;
  for (const char* c : {"MIW", "WS0", "WS1", "WS2", "WS3", "WS4", "WS5"}) {
    stats::Sample s{c, {}};
    for (double v : by[c]) s.values.push_back(v - sum / n);
    g.push_back(s);
  }
  return g;
}

TEST(Analyse, MarkersAgainstAnIndependentRecomputation) {
  const auto rows = metrics::parse_csv(testing::synthetic_metrics(), "synthetic");
  const Analysis a = analyse(rows, {0.1, 0.05});
  const TestBlock* b = find(a.markers, "1", 0);
  ASSERT_NE(b, nullptr);
  ASSERT_TRUE(b->tested);
  const auto groups = exp1_groups(rows);
  ASSERT_EQ(b->groups.size(), 7u);
  EXPECT_EQ(b->groups[0].n, 100u);
  const stats::T1wayResult want = stats::t1way(groups, 0.1);
  EXPECT_NEAR(b->omnibus.F, want.F, 1e-12 * want.F);
  EXPECT_NEAR(b->omnibus.df2, want.df2, 1e-12 * want.df2);
  EXPECT_LE(b->omnibus.df2, 245.78);  // the 10%-trimming bound for 7 x 100
  EXPECT_TRUE(b->significant);
  ASSERT_TRUE(b->posthoc_done);
  ASSERT_EQ(b->posthoc.comparisons.size(), 21u);  // Holm across all 21 pairs
  const auto lw = stats::lincon(groups, {0.1, 0.05, stats::Adjust::holm, stats::CritMethod::wrs2});
  for (std::size_t i = 0; i < 21; ++i) {
    const auto& c = b->posthoc.comparisons[i];
    EXPECT_NEAR(c.p_adjusted, lw.comparisons[i].p_adjusted, 1e-14);
    if (c.group1 == "MIW") {
      // WS5 was built 0.3 below the others; the rest share MIW's distribution.
      if (c.group2 == "WS5")
        EXPECT_EQ(significance_mark(c.p_adjusted), "***");
      else
        EXPECT_EQ(significance_mark(c.p_adjusted), "n.s.") << c.group2;
    }
  }
  // M and SD are the plain mean and SD of the 100 differences.
  double m = 0;
  for (double v : groups[0].values) m += v;
  m /= 100;
  EXPECT_NEAR(b->groups[0].mean, m, 1e-12);
}

TEST(Analyse, IdenticalConditionsAndSkips) {
  const Analysis a = analyse(metrics::parse_csv(testing::synthetic_metrics(), "s"), {0.1, 0.05});
  const TestBlock* e6 = find(a.markers, "6", 0);
  ASSERT_NE(e6, nullptr);
  ASSERT_TRUE(e6->tested);
  EXPECT_NEAR(
      e6->baseline,
      3.0 + 0.1 *
                [] {
                  double s = 0;
                  for (int i = 0; i < 100; ++i) s += testing::wiggle(i);
                  return s / 100;
                }(),
      1e-12);
  // Seven identical conditions: F is 0 up to the rounding of the weighted grand mean.
  EXPECT_LT(e6->omnibus.F, 1e-20);
  EXPECT_NEAR(e6->omnibus.p_value, 1.0, 1e-12);
  EXPECT_FALSE(e6->significant);
  EXPECT_FALSE(e6->posthoc_done);
  const TestBlock* e4p1 = find(a.markers, "4", 1);
  ASSERT_NE(e4p1, nullptr);
  EXPECT_FALSE(e4p1->tested);
  EXPECT_NE(e4p1->skipped.find("WS3"), std::string::npos);
  ASSERT_NE(find(a.markers, "4", 0), nullptr);
  EXPECT_TRUE(find(a.markers, "4", 0)->tested);
  // val_loss: exps 1, 2, 3 tested with post-hoc; exp 6 alone cannot be compared with 7.
  ASSERT_EQ(a.val_loss.size(), 2u);
  EXPECT_EQ(a.val_loss[0].experiment, "1,2,3");
  EXPECT_TRUE(a.val_loss[0].posthoc_done);
  for (const auto& c : a.val_loss[0].posthoc.comparisons)
    EXPECT_EQ(significance_mark(c.p_adjusted), "***");
  EXPECT_FALSE(a.val_loss[1].tested);
  bool noted = false;
  for (const auto& n : a.notes) noted |= n.find("exp 4 phase 1") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(Analyse, NamesRunsWhoseOutputIsDeadAtTheEnd) {
  std::string csv = "experiment,phase,run,epoch,condition,metric,value\n";
  // run 0 alive throughout; run 1 dead in every epoch; run 2 alive, then dead in the last
  // two; run 3 dead first, revived at the end (not listed). Exp 4 phase 1 run 0 dead.
  const double act[4][3] = {{0.3, 0.2, 0.25}, {0, 0, 0}, {0.1, 0, 0}, {0, 0, 0.4}};
  for (int r = 0; r < 4; ++r)
    for (int e = 0; e < 3; ++e)
      csv += "1,0," + std::to_string(r) + "," + std::to_string(e) + ",-,main_active," +
             std::to_string(act[r][e]) + "\n";
  csv += "4,1,0,0,-,main_active,0\n4,0,0,0,-,main_active,0.5\n";
  const Analysis a = analyse(metrics::parse_csv(csv, "d.csv"), {0.1, 0.05});
  ASSERT_EQ(a.dead_runs.size(), 3u);
  EXPECT_EQ(a.dead_runs[0].experiment, "1");
  EXPECT_EQ(a.dead_runs[0].run, 1);
  EXPECT_EQ(a.dead_runs[0].dead_epochs, 3);
  EXPECT_EQ(a.dead_runs[1].run, 2);
  EXPECT_EQ(a.dead_runs[1].dead_epochs, 2);
  EXPECT_EQ(a.dead_runs[1].epochs, 3);
  EXPECT_EQ(a.dead_runs[2].experiment, "4");
  EXPECT_EQ(a.dead_runs[2].phase, 1);
  const std::string text = summary_text(a);
  EXPECT_NE(text.find("exp 1 phase 0 run 1: dead in 3 of 3 epochs"), std::string::npos) << text;
  EXPECT_EQ(text.find("run 3"), std::string::npos) << text;
  // Files without main_active rows (older runs, other tools) list nothing.
  EXPECT_TRUE(analyse(metrics::parse_csv(testing::synthetic_metrics(), "s"), {0.1, 0.05})
                  .dead_runs.empty());
}

TEST(MetricsCsv, SeveralFilesTogetherAndTheSameRowInTwo) {
  efference::testing::TempDir dir("efference-report", "files");
  const std::string h = "experiment,phase,run,epoch,condition,metric,value\n";
  const auto a = dir.path / "a.csv", b = dir.path / "b.csv", c = dir.path / "c.csv";
  std::ofstream(a) << h << "1,0,0,0,-,val_loss,1\n";
  std::ofstream(b) << h << "2,0,0,0,-,val_loss,2\n1,0,0,1,-,val_loss,3\n";
  std::ofstream(c) << h << "1,0,0,0,-,val_loss,4\n";
  const auto rows = metrics::read_csvs({a, b});
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1].experiment, "2");
  try {
    metrics::read_csvs({a, b, c});
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(
        m.find(c.string() + ": exp 1 phase 0 run 0 epoch 0 - val_loss is also in " + a.string()),
        std::string::npos)
        << m;
  }
}

TEST(Analyse, WritesTheTables) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("efference_report_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const Analysis a = analyse(metrics::parse_csv(testing::synthetic_metrics(), "s"), {0.1, 0.05});
  const auto files = write_tables(a, dir);
  for (const char* f :
       {"tests.csv", "groups.csv", "posthoc.csv", "summary.txt", "exp1_3_markers.tex",
        "table3_exp4.tex", "table5_exp6_7.tex", "val_loss.tex"})
    EXPECT_TRUE(std::filesystem::exists(dir / "tables" / f)) << f;
  EXPECT_FALSE(std::filesystem::exists(dir / "tables" / "table4_exp5.tex"));  // no exp 5 rows
  const std::string t1 = read_file(dir / "tables" / "exp1_3_markers.tex");
  EXPECT_NE(t1.find("\\toprule"), std::string::npos);
  EXPECT_NE(t1.find("Model vs WS5 & ***"), std::string::npos) << t1;
  EXPECT_NE(t1.find("Model vs WS0 & n.s."), std::string::npos) << t1;
  EXPECT_NE(t1.find("tr = 0.1, alpha = 0.05"), std::string::npos);
  const std::string t5 = read_file(dir / "tables" / "table5_exp6_7.tex");
  EXPECT_NE(t5.find("Not shown: Exp.~6"), std::string::npos) << t5;
  const std::string summary = read_file(dir / "tables" / "summary.txt");
  EXPECT_NE(summary.find("Exp. 1, phase 0"), std::string::npos);
  EXPECT_NE(summary.find("F(6, "), std::string::npos);
  EXPECT_NE(summary.find("MIW vs WS5 p < 0.0001 ***"), std::string::npos) << summary;
  const std::string posthoc = read_file(dir / "tables" / "posthoc.csv");
  std::istringstream ss(posthoc);
  std::string line;
  int reported = 0, lines = 0;
  std::getline(ss, line);
  while (std::getline(ss, line)) {
    ++lines;
    reported += line.find(",1,21,") != std::string::npos;
  }
  EXPECT_EQ(lines, 21 + 21 + 3);  // exp 1, exp 4 phase 0, val_loss 1-3
  std::filesystem::remove_all(dir);
}

// Schedule rows beside the paper's: the paper's test keeps its seven groups and numbers; a
// second test per phase puts the schedules beside them, and its pairs with a schedule are
// the reported ones, in the CSV tables, the summary and their own LaTeX table.
TEST(Analyse, SchedulesAreTestedBesideThePapersConditions) {
  std::string text = testing::synthetic_metrics();
  for (int r = 0; r < 10; ++r)
    for (int ep = 0; ep < 10; ++ep)
      for (const char* c : {"ramp_WS0_WS5", "switch_WS2_WS4"})
        text += "1,0," + std::to_string(r) + "," + std::to_string(ep) + "," + c + ",markers," +
                std::to_string(2.0 + (c[0] == 'r' ? 0.9 : 0.45) + 0.2 * testing::wiggle(r + ep)) +
                "\n";
  const Analysis plain = analyse(metrics::parse_csv(testing::synthetic_metrics(), "s"), {});
  const Analysis a = analyse(metrics::parse_csv(text, "s"), {});
  const TestBlock* paper = find(a.markers, "1", 0);
  ASSERT_NE(paper, nullptr);
  EXPECT_EQ(paper->groups.size(), 7u);
  EXPECT_EQ(paper->omnibus.F, find(plain.markers, "1", 0)->omnibus.F);
  ASSERT_EQ(a.schedules.size(), 1u);
  const TestBlock& s = a.schedules[0];
  EXPECT_EQ(s.what, "schedules");
  EXPECT_EQ(s.baseline, paper->baseline);
  ASSERT_EQ(s.groups.size(), 9u);
  EXPECT_EQ(s.groups[7].label, "ramp_WS0_WS5");
  EXPECT_EQ(s.groups[8].label, "switch_WS2_WS4");
  ASSERT_TRUE(s.posthoc_done);
  EXPECT_EQ(s.posthoc.comparisons.size(), 36u);
  EXPECT_TRUE(plain.schedules.empty());

  const efference::testing::TempDir dir{"efference-report", "schedules"};
  write_tables(a, dir.path);
  const std::string tex = read_file(dir.path / "tables" / "schedules_markers.tex");
  EXPECT_NE(tex.find("Exp.~1 Ph.~0"), std::string::npos) << tex;
  EXPECT_NE(tex.find("ramp\\_WS0\\_WS5 vs MIW & ***"), std::string::npos) << tex;
  EXPECT_NE(tex.find("switch\\_WS2\\_WS4 vs ramp\\_WS0\\_WS5 & ***"), std::string::npos) << tex;
  EXPECT_EQ(tex.find("Model vs"), std::string::npos) << tex;
  const std::string summary = read_file(dir.path / "tables" / "summary.txt");
  EXPECT_NE(summary.find("with the schedules): F(8, "), std::string::npos) << summary;
  EXPECT_NE(summary.find("MIW vs ramp_WS0_WS5 p < 0.0001 ***"), std::string::npos) << summary;
  const std::string posthoc = read_file(dir.path / "tables" / "posthoc.csv");
  EXPECT_NE(posthoc.find("schedules,\"1\",0,WS5,switch_WS2_WS4,"), std::string::npos);
  EXPECT_NE(read_file(dir.path / "tables" / "tests.csv").find("schedules,\"1\",0,"),
            std::string::npos);
  bool noted = false;
  for (const std::string& n : a.notes)
    noted |= n.find(
                 "condition ramp_WS0_WS5 is not one of MIW, WS0..WS5; not in the paper's test "
                 "(tested with them in the schedules' test)") != std::string::npos;
  EXPECT_TRUE(noted);
  // Without schedule rows the tables are the paper's alone.
  const efference::testing::TempDir none{"efference-report", "no-schedules"};
  write_tables(plain, none.path);
  EXPECT_FALSE(std::filesystem::exists(none.path / "tables" / "schedules_markers.tex"));
}

TEST(MetricsCsv, ErrorsNameTheLine) {
  auto err = [](const std::string& text) {
    try {
      metrics::parse_csv(text, "m.csv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string h = "experiment,phase,run,epoch,condition,metric,value\n";
  EXPECT_NE(err("exp,phase\n").find("m.csv:1: expected the header"), std::string::npos);
  EXPECT_NE(err(h + "1,0,0,0,raw,markers,2\n1,0,0,x,raw,markers,2\n").find("m.csv:3: epoch 'x'"),
            std::string::npos);
  EXPECT_NE(err(h + "1,0,0,0,WSX,markers,2\n").find("condition 'WSX'"), std::string::npos);
  EXPECT_NE(err(h + "1,0,0,0,-,Val-Loss,2\n").find("metric 'Val-Loss'"), std::string::npos);
  // The trainer's extra per-head metrics are read (and not tested by analyse).
  EXPECT_EQ(err(h + "1,0,0,0,-,val_main,2\n1,0,0,0,-,miw_visual,0.3\n"), "");
  EXPECT_NE(err(h + "1,0,0,0,-,markers,2\n").find("need a condition"), std::string::npos);
  // A condition's own mask and error rows beside the trainer's; raw has no mask, and the other
  // metrics are the trainer's alone.
  EXPECT_EQ(err(h + "1,0,0,0,-,val_main,2\n1,0,0,0,MIW,val_main,2\n1,0,0,0,WS3,main_masked,0.2\n"
                    "1,0,0,0,soft_poisson,arm_iou,0.1\n1,0,0,0,WS0,flow_iou,0.3\n"),
            "");
  EXPECT_NE(err(h + "1,0,0,0,raw,main_masked,0.2\n").find("not raw"), std::string::npos);
  EXPECT_NE(err(h + "1,0,0,0,MIW,val_loss,2\n").find("take the condition '-'"), std::string::npos);
  EXPECT_NE(err(h + "1,0,0,0,-,val_loss,nan\n").find("not a finite number"), std::string::npos);
  EXPECT_NE(err(h + "1,0,0,0,-,val_loss,1\n1,0,0,0,-,val_loss,2\n").find("m.csv:3: duplicate"),
            std::string::npos);
  EXPECT_EQ(format_p(0.00001), "p < 0.0001");
  EXPECT_EQ(format_p(0.009), "p = 0.009");
  EXPECT_EQ(format_p(0.46), "p = 0.46");
  EXPECT_EQ(format_p(1.0), "p = 1.0");
  EXPECT_EQ(significance_mark(0.0009), "***");
  EXPECT_EQ(significance_mark(0.05), "n.s.");
}

}  // namespace
}  // namespace efference::report

namespace efference::report {
namespace {

// Each condition's prediction error (val_main rows of a condition): the same test as the
// markers, without a baseline; the trainer's own val_main (condition "-") is not a group.
TEST(Analyse, TestsEachConditionsPredictionError) {
  std::vector<MetricRow> rows = metrics::parse_csv(testing::synthetic_metrics(), "s");
  int k = 0;
  for (int r = 0; r < 10; ++r)
    for (int ep = 0; ep < 10; ++ep) {
      rows.push_back({"1", 0, r, ep, "-", "val_main", 9.0});
      for (const std::string& c : metrics::attenuated_conditions())
        rows.push_back({"1", 0, r, ep, c, "val_main",
                        (c == "WS5" ? 4e-5 : 3e-5) + 1e-6 * testing::wiggle(++k)});
    }
  const Analysis a = analyse(rows, {0.1, 0.05});
  ASSERT_EQ(a.prediction.size(), 1u);
  const TestBlock& b = a.prediction[0];
  EXPECT_EQ(b.what, "val_main");
  ASSERT_EQ(b.groups.size(), 7u);
  EXPECT_EQ(b.groups[0].label, "MIW");
  EXPECT_NEAR(b.groups[0].mean, 3e-5, 1e-6);  // not the trainer's 9.0, not minus a baseline
  ASSERT_TRUE(b.posthoc_done);
  for (const auto& c : b.posthoc.comparisons) {
    if (c.group1 == "MIW" && c.group2 == "WS5") {
      EXPECT_LT(c.p_adjusted, 0.001);
    }
  }
  const auto dir = std::filesystem::temp_directory_path() /
                   ("efference_report_val_main_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  write_tables(a, dir);
  const std::string t = read_file(dir / "tables" / "exp1_3_markers_val_main.tex");
  EXPECT_NE(t.find("Model vs WS5 & ***"), std::string::npos) << t;
  EXPECT_NE(read_file(dir / "tables" / "tests.csv").find("val_main,\"1\",0,"), std::string::npos);
  EXPECT_NE(read_file(dir / "tables" / "summary.txt").find("each condition's prediction error"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace efference::report
