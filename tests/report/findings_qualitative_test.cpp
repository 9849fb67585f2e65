// The qualitative rows on synthetic per-run metrics: a claimed effect that is there holds, the
// opposite effect is reversed, no effect does not hold, missing rows are no data; paired
// runs (the same models) are told from models trained apart; the Figs. 5/6 row from frames.
#pragma GCC diagnostic ignored \
    "-Wrestrict"  // GCC 12 false positive in string operator+ (bug 105329)
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "report/findings.hpp"

namespace efference::report {
namespace {

double wiggle(int i) { return std::sin(12.9898 * i + 4.1414 * std::sin(0.731 * i)); }

// One per-epoch metric of 5 runs x 4 epochs, value(run) plus a little noise.
template <class F>
void add(std::vector<MetricRow>& rows, const std::string& e, int phase, const std::string& cond,
         const std::string& metric, F value) {
  static int k = 0;
  for (int r = 0; r < 5; ++r)
    for (int ep = 0; ep < 4; ++ep)
      rows.push_back({e, phase, r, ep, cond, metric, value(r) + 1e-4 * wiggle(++k)});
}

// Training losses without noise: two experiments given the same are the same models.
void add_train_loss(std::vector<MetricRow>& rows, const std::string& e, int phase, double v) {
  for (int r = 0; r < 5; ++r)
    for (int ep = 0; ep < 4; ++ep) rows.push_back({e, phase, r, ep, "-", "train_loss", v + r});
}

const Finding& find(const std::vector<Finding>& rows, const std::string& item) {
  for (const Finding& f : rows)
    if (f.item == item) return f;
  static const Finding none;
  ADD_FAILURE() << "no row " << item;
  return none;
}

TEST(FindingsQualitative, Fig4PairedAndApart) {
  std::vector<MetricRow> rows;
  // Exps 1 and 2 are the same models (identical training losses); exp 3 trained apart.
  for (const char* e : {"1", "2"}) add_train_loss(rows, e, 0, 1e-4);
  add_train_loss(rows, "3", 0, 2e-4);
  add(rows, "1", 0, "-", "miw_motor", [](int r) { return 0.30 + 0.01 * r; });
  add(rows, "2", 0, "-", "miw_motor", [](int r) { return 0.32 + 0.01 * r; });  // higher: holds
  add(rows, "3", 0, "-", "miw_motor", [](int r) { return 0.25 + 0.01 * r; });  // lower: reversed
  add(rows, "1", 0, "-", "miw_proprio", [](int r) { return 0.40 + 0.01 * r; });
  add(rows, "2", 0, "-", "miw_proprio", [](int r) { return 0.40 + 0.01 * (4 - r); });  // n.s.
  const std::vector<Finding> q = qualitative_findings(rows, {}, 0.05);
  const Finding& m2 = find(q, "MIW motor weight, exp 2 (DS2) - exp 1 (DS1)");
  EXPECT_EQ(m2.verdict, Verdict::Holds) << m2.ours;
  EXPECT_NE(m2.ours.find("same models"), std::string::npos) << m2.ours;
  EXPECT_NE(m2.ours.find("5 of 5 runs above 0"), std::string::npos) << m2.ours;
  const Finding& m3 = find(q, "MIW motor weight, exp 3 (DS3) - exp 1 (DS1)");
  EXPECT_EQ(m3.verdict, Verdict::Reversed) << m3.ours;
  EXPECT_NE(m3.ours.find("trained apart"), std::string::npos) << m3.ours;
  EXPECT_EQ(find(q, "MIW proprioceptive weight, exp 2 (DS2) - exp 1 (DS1)").verdict,
            Verdict::DoesNotHold);
  EXPECT_EQ(find(q, "MIW proprioceptive weight, exp 3 (DS3) - exp 1 (DS1)").verdict,
            Verdict::NoData);
  for (const Finding& f : q) EXPECT_EQ(f.kind, FindingKind::Qualitative);
}

TEST(FindingsQualitative, PhasesOfExps4And5) {
  std::vector<MetricRow> rows;
  for (int ph = 0; ph < 6; ++ph) {
    const bool ds3 = ph == 1 || ph == 4 || ph == 5;
    add(rows, "4", ph, "-", "miw_visual", [&](int r) { return (ds3 ? 0.2 : 0.3) + 0.01 * r; });
    add(rows, "4", ph, "-", "miw_motor", [&](int r) { return (ds3 ? 0.3 : 0.4) + 0.01 * r; });
    // Fig. 8: WS0 loses 0.3 on MIW in the DS3 phases, WS4 gains 0.2.
    add(rows, "4", ph, "MIW", "markers", [](int r) { return 8.0 + 0.1 * r; });
    add(rows, "4", ph, "WS0", "markers", [&](int r) { return (ds3 ? 7.9 : 8.2) + 0.1 * r; });
    add(rows, "4", ph, "WS4", "markers", [&](int r) { return (ds3 ? 8.1 : 7.9) + 0.1 * r; });
    for (const char* e : {"4", "5"}) add_train_loss(rows, e, ph, 1e-4);
    add(rows, "4", ph, "-", "val_loss", [](int r) { return 1e-4 + 1e-6 * r; });
    add(rows, "5", ph, "-", "val_loss",
        [&](int r) { return (ph == 2 ? 0.9e-4 : 3e-4) + 1e-6 * r; });
  }
  const std::vector<Finding> q = qualitative_findings(rows, {}, 0.05);
  EXPECT_EQ(find(q, "exp 4 MIW visual weight, DS3 phases (1, 4, 5) - DS1 phases (0, 2, 3)").verdict,
            Verdict::Holds);
  EXPECT_EQ(find(q, "exp 4 MIW motor weight, DS3 phases (1, 4, 5) - DS1 phases (0, 2, 3)").verdict,
            Verdict::Reversed);
  EXPECT_EQ(find(q, "exp 5 MIW motor weight, DS3 phases (1, 4, 5) - DS1 phases (0, 2, 3)").verdict,
            Verdict::NoData);
  EXPECT_EQ(find(q, "exp 4 markers WS0 - MIW, DS3 phases - DS1 phases").verdict, Verdict::Holds);
  EXPECT_EQ(find(q, "exp 4 markers WS4 - MIW, DS3 phases - DS1 phases").verdict, Verdict::Holds);
  EXPECT_EQ(find(q, "val_loss exp 5 (DS3) - exp 4 (DS1), phase 0").verdict, Verdict::Holds);
  EXPECT_EQ(find(q, "val_loss exp 5 (DS3) - exp 4 (DS1), phase 2").verdict, Verdict::Reversed);
}

TEST(FindingsQualitative, Figs5And6FromFrames) {
  const char* item = "per-frame correlation of the MIW visual weight with the arm's share";
  EXPECT_EQ(find(qualitative_findings({}, {}, 0.05), item).verdict, Verdict::NoData);
  FrameSeries s{"exp 1 run 0", "sequence/frames.csv", {}, {}};
  for (int i = 0; i < 50; ++i) {
    s.arm_share.push_back(0.01 * i);
    s.visual.push_back(0.3 - 0.1 * 0.01 * i + 0.002 * wiggle(i));
  }
  const std::vector<Finding> q = qualitative_findings({}, {s}, 0.05);
  const Finding& f = find(q, item);
  EXPECT_EQ(f.verdict, Verdict::Holds) << f.ours;
  EXPECT_EQ(f.note, "from sequence/frames.csv");
  for (double& v : s.visual) v = 0.6 - v;  // rises with the arm
  EXPECT_EQ(find(qualitative_findings({}, {s}, 0.05), item).verdict, Verdict::Reversed);
}

}  // namespace
}  // namespace efference::report
