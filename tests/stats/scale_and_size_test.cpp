// The tests are scale-invariant, so data of any finite size give the statistics of the same
// data near 1 (issue 13: yuen at 1e78, lincon at 1e150, t1way near 1e308 failed with a NaN
// df), and lincon's critical values are computed once per distinct df, fast enough for 100
// groups, with a stated limit beyond.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "stats/stats.hpp"

namespace efference::stats {
namespace {

// snprintf, not "g" + std::to_string(j): GCC 12 warns falsely there (-Wrestrict).
std::string label(int j) {
  char b[16];
  std::snprintf(b, sizeof b, "g%d", j);
  return b;
}

std::vector<Sample> groups(int J, int n, double scale) {
  std::vector<Sample> g;
  unsigned s = 12345;
  for (int j = 0; j < J; ++j) {
    Sample x{label(j), {}};
    for (int i = 0; i < n; ++i) {
      s = s * 1103515245u + 12345u;
      x.values.push_back(scale * (static_cast<double>((s >> 8) % 1000) / 100.0 + 0.3 * j));
    }
    g.push_back(std::move(x));
  }
  return g;
}

// Powers of two scale exactly, so the scale-free results are equal bit for bit and the
// others are the small-data ones times the factor.
TEST(Scale, PowerOfTwoFactorsGiveTheSameBits) {
  const auto small = groups(4, 12, 1.0);
  for (int e : {300, 1000, -300, -1000}) {
    const auto big = groups(4, 12, std::ldexp(1.0, e));
    const YuenResult a = yuen(small[0], small[1]), b = yuen(big[0], big[1]);
    EXPECT_EQ(a.Tn, b.Tn) << e;
    EXPECT_EQ(a.df, b.df) << e;
    EXPECT_EQ(a.p_value, b.p_value) << e;
    EXPECT_EQ(std::ldexp(a.diff, e), b.diff) << e;
    EXPECT_EQ(std::ldexp(a.ci_lower, e), b.ci_lower) << e;
    EXPECT_EQ(std::ldexp(a.groups[0].sd, e), b.groups[0].sd) << e;
    const T1wayResult t = t1way(small), u = t1way(big);
    EXPECT_EQ(t.F, u.F) << e;
    EXPECT_EQ(t.df2, u.df2) << e;
    EXPECT_EQ(t.p_value, u.p_value) << e;
    EXPECT_EQ(std::ldexp(t.xtilde, e), u.xtilde) << e;
    const LinconResult l = lincon(small), m = lincon(big);
    for (std::size_t i = 0; i < l.comparisons.size(); ++i) {
      EXPECT_EQ(l.comparisons[i].df, m.comparisons[i].df) << e;
      EXPECT_EQ(l.comparisons[i].p_adjusted, m.comparisons[i].p_adjusted) << e;
      EXPECT_EQ(std::ldexp(l.comparisons[i].se, e), m.comparisons[i].se) << e;
    }
  }
}

// The issue's cases: factors that are not powers of two round each value once.
TEST(Scale, HugeFiniteValuesAsInTheIssue) {
  const auto small = groups(3, 10, 1.0);
  const auto rel = [](double a, double b) { return std::abs(a - b) / std::abs(a); };
  const YuenResult y0 = yuen(small[0], small[1]);
  const auto y78 = groups(3, 10, 1e78);
  const YuenResult y = yuen(y78[0], y78[1]);
  EXPECT_LT(rel(y0.df, y.df), 1e-12);
  EXPECT_LT(rel(y0.p_value, y.p_value), 1e-12);
  EXPECT_LT(rel(y0.diff * 1e78, y.diff), 1e-12);

  const LinconResult l0 = lincon(small);
  const LinconResult l = lincon(groups(3, 10, 1e150));
  for (std::size_t i = 0; i < l.comparisons.size(); ++i) {
    EXPECT_LT(rel(l0.comparisons[i].df, l.comparisons[i].df), 1e-12);
    EXPECT_LT(rel(l0.comparisons[i].p_value, l.comparisons[i].p_value), 1e-12);
  }
  // Near the largest double: values up to 1.7e308, so no sum or square may leave the range.
  const T1wayResult t0 = t1way(small);
  const T1wayResult t = t1way(groups(3, 10, 1.5e307));
  EXPECT_TRUE(std::isfinite(t.df2));
  EXPECT_LT(rel(t0.F, t.F), 1e-12);
  EXPECT_LT(rel(t0.df2, t.df2), 1e-12);
  EXPECT_LT(rel(t0.p_value, t.p_value), 1e-12);
}

TEST(LinconSize, OneQuantilePerDistinctDf) {
  // Copies of one group give every pair the same df: one quantile serves all 780 pairs.
  std::vector<Sample> g = groups(1, 12, 1.0);
  for (int j = 1; j < 40; ++j) {
    Sample s = g[0];
    s.label = label(j);
    g.push_back(std::move(s));
  }
  const auto t0 = std::chrono::steady_clock::now();
  const LinconResult r = lincon(g);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.comparisons.size(), 780u);
  for (const Comparison& c : r.comparisons) EXPECT_EQ(c.crit, r.comparisons[0].crit);
  EXPECT_DOUBLE_EQ(r.comparisons[0].crit, smm_quantile(0.95, 780, r.comparisons[0].df));
  // 780 separate quantiles took about 8 s before; one takes milliseconds.
  EXPECT_LT(s, 2.0);
}

TEST(LinconSize, DistinctDfsMatchTheQuantileAndTheLimitIsStated) {
  const LinconResult r = lincon(groups(30, 8, 1.0));  // 435 pairs, distinct df
  ASSERT_EQ(r.comparisons.size(), 435u);
  for (std::size_t i = 0; i < r.comparisons.size(); i += 97)
    EXPECT_DOUBLE_EQ(r.comparisons[i].crit, smm_quantile(0.95, 435, r.comparisons[i].df));
  try {
    lincon(groups(static_cast<int>(kLinconMaxGroups) + 1, 3, 1.0));
    FAIL() << "no error above the limit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 150 groups"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace efference::stats
