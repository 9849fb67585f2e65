// Hand-computed checks and edge cases beside the oracle: R's p.adjust on a small vector,
// a trimmed mean and Winsorized variance worked by hand, and the errors efference raises
// where WRS2 would return NaN or stop.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "stats/format.hpp"
#include "stats/stats.hpp"

namespace efference::stats {
namespace {

TEST(PAdjust, HolmAndHochbergByHand) {
  const std::vector<double> p = {0.01, 0.04, 0.03, 0.005};
  // Sorted: 0.005, 0.01, 0.03, 0.04 -> Holm 4*.005=.02, 3*.01=.03, 2*.03=.06, max(.06,.04)
  const std::vector<double> holm = p_adjust(p, Adjust::holm);
  EXPECT_DOUBLE_EQ(holm[3], 0.02);
  EXPECT_DOUBLE_EQ(holm[0], 0.03);
  EXPECT_DOUBLE_EQ(holm[2], 0.06);
  EXPECT_DOUBLE_EQ(holm[1], 0.06);
  // Hochberg from the top: .04, min(.04, 2*.03=.06)=.04, min(.04, 3*.01)=.03, min(.03, .02)
  const std::vector<double> hoch = p_adjust(p, Adjust::hochberg);
  EXPECT_DOUBLE_EQ(hoch[1], 0.04);
  EXPECT_DOUBLE_EQ(hoch[2], 0.04);
  EXPECT_DOUBLE_EQ(hoch[0], 0.03);
  EXPECT_DOUBLE_EQ(hoch[3], 0.02);
  EXPECT_EQ(p_adjust(std::vector<double>{0.6, 0.7}, Adjust::holm), (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(parse_adjust("hochberg"), Adjust::hochberg);
  EXPECT_THROW(parse_adjust("bonferroni"), UsageError);
}

TEST(Trimmed, ByHand) {
  // n = 10, tr = .2: g = 2; trimmed: 3..8 of the sorted values.
  const std::vector<double> x = {10, 1, 9, 2, 8, 3, 7, 4, 6, 100};
  EXPECT_DOUBLE_EQ(trimmed_mean(x, 0.2), (3 + 4 + 6 + 7 + 8 + 9) / 6.0);
  // Winsorized: 3 3 3 4 6 7 8 9 9 9 -> mean 6.1, var = sum (x - 6.1)^2 / 9.
  const double m = 6.1;
  const double ss = 3 * (3 - m) * (3 - m) + (4 - m) * (4 - m) + (6 - m) * (6 - m) +
                    (7 - m) * (7 - m) + (8 - m) * (8 - m) + 3 * (9 - m) * (9 - m);
  EXPECT_NEAR(winsorized_variance(x, 0.2), ss / 9, 1e-14);
  const GroupSummary s = summarize({"a", x}, 0.2);
  EXPECT_EQ(s.g, 2u);
  EXPECT_EQ(s.h, 6u);
  EXPECT_NEAR(s.d, 9 * (ss / 9) / (6 * 5), 1e-14);
  EXPECT_DOUBLE_EQ(s.mean, 15.0);
  EXPECT_THROW(trimmed_mean(x, 0.5), InputError);
  EXPECT_THROW(summarize({"one", {1.0}}, 0.2), InputError);
  EXPECT_THROW(summarize({"nan", {1.0, NAN}}, 0.2), InputError);
}

TEST(Edge, T1wayZeroWinsorizedVarianceIsWrs2sError) {
  const std::vector<Sample> g = {{"a", {1, 2, 3, 4, 5}}, {"b", {5, 5, 5, 5, 5}}};
  try {
    t1way(g, 0.2);
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("Winsorized variance of 0"), std::string::npos);
    EXPECT_NE(m.find("'b'"), std::string::npos);
  }
  EXPECT_THROW(t1way({g[0]}, 0.2), InputError);
}

TEST(Edge, YuenBothConstantIsAnError) {
  EXPECT_THROW(yuen({"a", {1, 1, 1, 1}}, {"b", {2, 2, 2, 2}}, 0.2), InputError);
  // One constant group is fine (WRS2 too): df = h_other - 1.
  const YuenResult r = yuen({"a", {1, 1, 1, 1, 1}}, {"b", {1, 2, 3, 4, 5}}, 0.2);
  EXPECT_NEAR(r.df, 2.0, 1e-12);
}

TEST(Edge, LinconDfBelowTwoNamesTheGroups) {
  const std::vector<Sample> g = {{"x", {1, 2, 3}}, {"y", {3, 7}}, {"z", {4, 5, 7}}};
  try {
    lincon(g, {});
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'y'"), std::string::npos) << m;
    EXPECT_NE(m.find("greater than or equal to 2"), std::string::npos) << m;
  }
}

TEST(Lincon, NumericCritForManyPairsAndOtherAlpha) {
  // 9 groups -> 36 pairs: beyond WRS2's table; crit must be the numeric SMM quantile.
  std::vector<Sample> g;
  for (int j = 0; j < 9; ++j) {
    Sample s{std::string(1, static_cast<char>('1' + j)),
             {}};  // GCC 12 -Wrestrict false positive on "g" + to_string
    for (int i = 0; i < 12; ++i) s.values.push_back(std::sin(1.7 * i + j) + 0.1 * j);
    g.push_back(s);
  }
  const LinconResult r = lincon(g, {0.2, 0.05, Adjust::holm, CritMethod::wrs2});
  ASSERT_EQ(r.comparisons.size(), 36u);
  const Comparison& c = r.comparisons[5];
  EXPECT_DOUBLE_EQ(c.crit, smm_quantile(0.95, 36, c.df));
  EXPECT_NEAR(c.ci_upper - c.ci_lower, 2 * c.crit * c.se, 1e-12);
  // Any alpha: numeric quantile; larger alpha, narrower interval.
  const LinconResult r10 = lincon(g, {0.2, 0.10, Adjust::holm, CritMethod::wrs2});
  EXPECT_LT(r10.comparisons[5].crit, c.crit);
  // The numeric method on a table-covered case differs from the table by interpolation only.
  std::vector<Sample> g3(g.begin(), g.begin() + 3);
  const LinconResult a = lincon(g3, {0.2, 0.05, Adjust::holm, CritMethod::wrs2});
  const LinconResult b = lincon(g3, {0.2, 0.05, Adjust::holm, CritMethod::numeric});
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(a.comparisons[i].crit, b.comparisons[i].crit, 0.02);
}

TEST(Format, JsonNumbersAndNonFinite) {
  EXPECT_EQ(json_number(0.1), "0.10000000000000001");
  EXPECT_EQ(json_number(NAN), "\"NaN\"");
  EXPECT_EQ(json_number(-INFINITY), "\"-Infinity\"");
  EXPECT_EQ(json_string("a\"b"), "\"a\\\"b\"");
  T1wayResult t;
  t.F = 2;
  t.df1 = 1;
  t.df2 = 3.5;
  t.p_value = 5e-102;
  EXPECT_EQ(to_json(t), "{\"F\":2,\"df1\":1,\"df2\":3.5,\"p_value\":5.0000000000000003e-102}\n");
}

}  // namespace
}  // namespace efference::stats
