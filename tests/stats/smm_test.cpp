// The Studentized maximum modulus critical values: WRS2's table and interpolation
// (reproduced exactly) and the numeric quantile (checked against the table at its two
// decimals, and against Student's t where C = 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "core/error.hpp"
#include "oracle_cases.hpp"
#include "stats/stats.hpp"

namespace efference::stats {
namespace {

struct GridRow {
  int C;
  double df, a05, a01;
};

std::vector<GridRow> load_grid() {
  std::ifstream in(testing::oracle_dir() / "smmcrit_grid.csv");
  EXPECT_TRUE(in.good());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "C,df,smmcrit_alpha05,smmcrit01_alpha01");
  std::vector<GridRow> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    GridRow r{};
    char c1, c2, c3;
    std::istringstream ss(line);
    ss >> r.C >> c1 >> r.df >> c2 >> r.a05 >> c3 >> r.a01;
    EXPECT_FALSE(ss.fail()) << line;
    rows.push_back(r);
  }
  return rows;
}

const double kNodes[] = {2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 16, 18, 20, 24, 30, 40, 60, 200};

// WRS2's typos: the oracle README's list (alpha, nu, C), plus alpha=.01 nu=3 C=26 (12.07;
// the distribution gives 12.038 and its neighbours 11.97 and 12.11 agree with it), which
// the README's grid does not reach (it has no C=26).
bool known_typo(double alpha, double nu, int C) {
  static const std::set<std::tuple<double, double, int>> t = {
      {0.05, 2, 9},  {0.01, 12, 6}, {0.01, 14, 9}, {0.01, 200, 16}, {0.01, 200, 17}, {0.01, 2, 15},
      {0.01, 2, 16}, {0.01, 2, 17}, {0.01, 2, 18}, {0.01, 2, 19},   {0.01, 3, 26}};
  return t.count({alpha, nu >= 200 ? 200.0 : nu, C}) > 0;
}

// WRS2's last row, labelled nu=200 and used for every nu >= 200, holds the nu=infinity
// quantiles ([2 Phi(c) - 1]^C = 1 - alpha: 2.24 for C=2, alpha=.05, where nu=200 gives 2.25).
double table_nu(double nu) { return nu >= 200 ? INFINITY : nu; }

// The table has two decimals, but about 5% of its entries are one unit off in the last
// place (its source rounded approximate values): the bound is one unit, 0.01, and most
// entries must be correctly rounded (within 0.005).
constexpr double kLastPlace = 0.01 + 1e-9;

TEST(Smm, Wrs2TableReproducesEveryGridEntry) {
  const auto grid = load_grid();
  ASSERT_GT(grid.size(), 100u);
  for (const GridRow& r : grid) {
    SCOPED_TRACE("C=" + std::to_string(r.C) + " df=" + std::to_string(r.df));
    EXPECT_NEAR(smmcrit_wrs2(r.df, r.C, 0.05), r.a05, 1e-12 * r.a05);
    EXPECT_NEAR(smmcrit_wrs2(r.df, r.C, 0.01), r.a01, 1e-12 * r.a01);
  }
}

TEST(Smm, NumericEqualsStudentTForOneComparison) {
  for (double nu : {1.0, 2.0, 2.5, 3.0, 4.2, 7.0, 10.999999999999998, 23.7, 183.343, 1000.0, 1e5}) {
    for (double alpha : {0.05, 0.01, 0.2}) {
      const boost::math::students_t t(nu);
      const double want = boost::math::quantile(boost::math::complement(t, alpha / 2));
      EXPECT_NEAR(smm_quantile(1 - alpha, 1, nu), want, 1e-10 * want) << nu << " " << alpha;
    }
  }
}

TEST(Smm, NumericMatchesTheTableAtItsTwoDecimals) {
  int checked = 0, rounded = 0, typos = 0;
  for (double alpha : {0.05, 0.01})
    for (double nu : kNodes)
      for (int C = 2; C <= 28; ++C) {
        const double table = smmcrit_wrs2(nu, C, alpha);
        const double numeric = smm_quantile(1 - alpha, C, table_nu(nu));
        const double err = std::abs(numeric - table);
        if (known_typo(alpha, nu, C)) {
          EXPECT_GT(err, 0.02) << "typo now matches? " << alpha << " " << nu << " " << C;
          ++typos;
          continue;
        }
        EXPECT_LE(err, kLastPlace) << "alpha=" << alpha << " nu=" << nu << " C=" << C
                                   << " table=" << table << " numeric=" << numeric;
        rounded += err <= 0.005 + 1e-9;
        ++checked;
      }
  EXPECT_EQ(typos, 11);
  EXPECT_EQ(checked, 2 * 20 * 27 - 11);
  EXPECT_GE(rounded, 0.9 * checked) << rounded << " of " << checked << " correctly rounded";
}

TEST(Smm, NumericAgainstTheGridFile) {
  // At table nodes the grid holds WRS2's entries (two decimals, see above). Between nodes
  // WRS2 interpolates linearly in 1/df, which adds its own error: large below nu=3 (0.5 at
  // nu=2.5, alpha=.01), between 60 and the "200" row (which holds nu=infinity), and next to
  // a typo. Elsewhere the interpolated value must stay within 0.03 of the distribution.
  int between = 0;
  double worst_checked = 0, worst_all = 0;
  for (const GridRow& r : load_grid()) {
    const bool node = std::find(std::begin(kNodes), std::end(kNodes), r.df) != std::end(kNodes);
    for (double alpha : {0.05, 0.01}) {
      const double table = alpha == 0.05 ? r.a05 : r.a01;
      if (known_typo(alpha, r.df, r.C)) continue;
      if (r.C == 1) {  // Student's t quantile: exact
        EXPECT_NEAR(smm_quantile(1 - alpha, 1, r.df), table, 1e-10 * table) << r.df;
        continue;
      }
      if (node || r.df >= 200) {
        EXPECT_LE(std::abs(smm_quantile(1 - alpha, r.C, table_nu(r.df)) - table), kLastPlace)
            << r.C << " " << r.df << " " << alpha;
        continue;
      }
      const double* hi = std::upper_bound(std::begin(kNodes), std::end(kNodes), r.df);
      const double lo = *(hi - 1);
      const double err = std::abs(smm_quantile(1 - alpha, r.C, r.df) - table);
      worst_all = std::max(worst_all, err);
      if (lo < 3 || *hi >= 200 || known_typo(alpha, lo, r.C) || known_typo(alpha, *hi, r.C))
        continue;
      EXPECT_LE(err, 0.03) << r.C << " " << r.df << " " << alpha;
      worst_checked = std::max(worst_checked, err);
      ++between;
    }
  }
  EXPECT_GT(between, 90);
  std::printf("|numeric - WRS2 interpolated| between nodes: max %.4f where checked, %.4f overall\n",
              worst_checked, worst_all);
}

TEST(Smm, CdfLimitsAndMonotone) {
  EXPECT_EQ(smm_cdf(0.0, 3, 10), 0.0);
  EXPECT_NEAR(smm_cdf(50.0, 3, 10), 1.0, 1e-12);
  double prev = 0;
  for (double c = 0.25; c < 8; c += 0.25) {
    const double v = smm_cdf(c, 21, 245.343);
    EXPECT_GT(v, prev);
    prev = v;
  }
  // nu -> infinity approaches [2 Phi(c) - 1]^C.
  EXPECT_NEAR(smm_cdf(2.5, 5, 1e7), smm_cdf(2.5, 5, INFINITY), 1e-6);
}

TEST(Smm, TableRefusesWhatWrs2Refuses) {
  EXPECT_THROW(smmcrit_wrs2(1.9, 3, 0.05), InputError);
  EXPECT_THROW(smmcrit_wrs2(NAN, 3, 0.05), InputError);
  EXPECT_THROW(smmcrit_wrs2(10, 29, 0.05), InputError);
  EXPECT_THROW(smmcrit_wrs2(10, 3, 0.1), InputError);
}

}  // namespace
}  // namespace efference::stats
