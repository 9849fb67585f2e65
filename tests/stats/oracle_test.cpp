// Every case in ../shared/stats-oracle (WRS2 1.1-7 in R 4.2.2), matched to the README's
// tolerances: statistics 1e-12 relative, p-values 1e-12 relative to the accurate upper tail
// and 1e-15 absolute to WRS2's own 1 - cdf, Holm/Hochberg 1e-14 absolute, and an error
// wherever WRS2 stops (or, for yuen with both groups constant, returns NaN).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "oracle_cases.hpp"
#include "stats/groups_csv.hpp"
#include "stats/stats.hpp"

namespace efference::stats {
namespace {

using testing::close_rel;
using testing::Json;
using testing::load_oracle_cases;
using testing::OracleCase;

constexpr double kRel = 1e-12;
constexpr double kPAbs = 1e-15;
constexpr double kAdjAbs = 1e-14;

// The README allows 1e-6 on its ill-conditioned case (means near 1e6 that differ by 1e-3),
// recognised here by its conditioning rather than its name.
double stat_tol(const Json& j) {
  return testing::mean_conditioning(j["per_group"]) > 1e6 ? 1e-6 : kRel;
}

std::vector<Sample> load(const OracleCase& c) {
  std::vector<Sample> g = read_groups_csv(c.csv);
  const Json& labels = c.json["groups"];
  EXPECT_EQ(g.size(), labels.arr.size());
  for (std::size_t i = 0; i < g.size() && i < labels.arr.size(); ++i)
    EXPECT_EQ(g[i].label, labels[i].str);
  return g;
}

#define EXPECT_REL(a, b, tol) \
  EXPECT_PRED3([](double x, double y, double t) { return close_rel(x, y, t); }, a, b, tol)
#define EXPECT_SCALED(a, b, tol, scale)                                                            \
  EXPECT_PRED4([](double x, double y, double t, double s) { return close_rel(x, y, t, s); }, a, b, \
               tol, scale)

// Our p (upper tail) against both of the oracle's p-values.
void expect_p(double ours, const Json& wrs2, const Json& upper) {
  EXPECT_LE(std::abs(ours - wrs2.number()), kPAbs) << "WRS2 1 - cdf";
  EXPECT_REL(ours, upper.number(), kRel);
}

std::size_t count_cases(const std::vector<OracleCase>& cs, const char* key) {
  std::size_t n = 0;
  for (const auto& c : cs) n += c.json.has(key);
  return n;
}

TEST(StatsOracle, FindsTheReferenceCases) {
  const auto cases = load_oracle_cases();
  // The 23 cases shipped in shared/; held-back ones in the same format only add to this.
  EXPECT_GE(cases.size(), 23u);
  EXPECT_EQ(count_cases(cases, "per_group"), cases.size());
}

TEST(StatsOracle, PerGroupQuantities) {
  for (const OracleCase& c : load_oracle_cases()) {
    SCOPED_TRACE(c.name);
    const std::vector<Sample> groups = load(c);
    const double tr = c.json["tr"].number();
    const Json& pg = c.json["per_group"];
    for (std::size_t j = 0; j < groups.size(); ++j) {
      const GroupSummary s = summarize(groups[j], tr);
      EXPECT_EQ(static_cast<double>(s.n), pg["n"][j].number());
      EXPECT_EQ(static_cast<double>(s.g), pg["g"][j].number());
      EXPECT_EQ(static_cast<double>(s.h), pg["h"][j].number());
      EXPECT_REL(s.trimmed_mean, pg["trimmed_mean"][j].number(), kRel);
      EXPECT_REL(s.winsorized_variance, pg["winsorized_variance"][j].number(), kRel);
      EXPECT_REL(s.winsorized_mean, pg["winsorized_mean"][j].number(), kRel);
      EXPECT_REL(s.d, pg["d"][j].number(), kRel);
      EXPECT_REL(trimmed_mean(groups[j].values, tr), pg["trimmed_mean"][j].number(), kRel);
    }
  }
}

TEST(StatsOracle, T1way) {
  int compared = 0, errors = 0;
  for (const OracleCase& c : load_oracle_cases()) {
    SCOPED_TRACE(c.name);
    const std::vector<Sample> groups = load(c);
    const double tr = c.json["tr"].number();
    const Json& o = c.json["t1way"];
    if (o.has("error") && !o["error"].is_null()) {
      try {
        t1way(groups, tr);
        ADD_FAILURE() << "expected WRS2's error: " << o["error"].str;
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(o["error"].str), std::string::npos) << e.what();
      }
      ++errors;
      continue;
    }
    const double tol = stat_tol(c.json);
    const T1wayResult r = t1way(groups, tr);
    EXPECT_REL(r.F, o["F"].number(), tol);
    EXPECT_EQ(r.df1, o["df1"].number());
    EXPECT_REL(r.df2, o["df2"].number(), kRel);
    EXPECT_REL(r.u, o["u"].number(), kRel);
    EXPECT_REL(r.xtilde, o["xtilde"].number(), kRel);
    EXPECT_REL(r.A, o["A"].number(), tol);
    EXPECT_REL(r.B, o["B"].number(), kRel);
    if (tol == kRel) {
      expect_p(r.p_value, o["p_value"], o["p_value_upper_tail"]);
    } else {
      EXPECT_LE(std::abs(r.p_value - o["p_value_upper_tail"].number()),
                1e-6 * o["p_value_upper_tail"].number() + kPAbs);
    }
    if (c.json.has("welch_oneway_test")) {  // tr = 0: Welch's ANOVA as R's oneway.test
      const Json& w = c.json["welch_oneway_test"];
      EXPECT_REL(r.F, w["F"].number(), kRel);
      EXPECT_REL(r.df2, w["df2"].number(), kRel);
      EXPECT_REL(r.p_value, w["p_value"].number(), kRel);
    }
    ++compared;
  }
  EXPECT_GT(compared, 0);
  EXPECT_GT(errors, 0);
}

void compare_lincon(const OracleCase& c, const std::vector<Sample>& groups, Adjust adjust) {
  const double tr = c.json["tr"].number(), alpha = c.json["alpha"].number();
  const Json& o = c.json["lincon"];
  const LinconResult r = lincon(groups, {tr, alpha, adjust, CritMethod::wrs2});
  const Json& cmp = o["comparisons"];
  ASSERT_EQ(r.comparisons.size(), cmp.arr.size());
  const std::size_t C = r.comparisons.size();
  // Where WRS2 runs its Monte Carlo (more than 28 pairs), its crit is not reproducible
  // outside R; efference uses the numeric SMM quantile there, checked separately.
  std::string src = o.has("crit_source") ? o["crit_source"].str : "";
  const bool monte_carlo =
      C > 28 || src.find("smmval") != std::string::npos || src.find("Monte") != std::string::npos;
  const double tol = stat_tol(c.json);
  for (std::size_t i = 0; i < C; ++i) {
    SCOPED_TRACE("pair " + std::to_string(i));
    const Comparison& x = r.comparisons[i];
    const Json& e = cmp[i];
    EXPECT_EQ(static_cast<double>(x.index1 + 1), e["index1"].number());
    EXPECT_EQ(static_cast<double>(x.index2 + 1), e["index2"].number());
    EXPECT_EQ(x.group1, e["group1"].str);
    EXPECT_EQ(x.group2, e["group2"].str);
    EXPECT_REL(x.psihat, e["psihat"].number(), tol);
    EXPECT_REL(x.se, e["se"].number(), kRel);
    EXPECT_REL(x.t, e["test_abs"].number(), tol);
    EXPECT_REL(x.df, e["df"].number(), kRel);
    if (!monte_carlo) {
      EXPECT_REL(x.crit, e["crit"].number(), kRel);
      // Scale: the two terms of psihat -/+ crit*se, since a bound near 0 cancels them.
      const double scale = std::abs(x.psihat) + x.crit * x.se;
      EXPECT_SCALED(x.ci_lower, e["ci_lower"].number(), tol, scale);
      EXPECT_SCALED(x.ci_upper, e["ci_upper"].number(), tol, scale);
    } else {
      EXPECT_DOUBLE_EQ(x.crit, smm_quantile(1.0 - alpha, static_cast<int>(C), x.df));
    }
    if (tol == kRel) {
      expect_p(x.p_value, e["p_unadjusted"], e["p_unadjusted_upper_tail"]);
      if (adjust == Adjust::holm) {
        EXPECT_LE(std::abs(x.p_adjusted - e["p_holm_from_upper_tail"].number()), kAdjAbs);
        EXPECT_LE(std::abs(x.p_adjusted - e["p_holm"].number()), kAdjAbs);
      } else {
        EXPECT_LE(std::abs(x.p_adjusted - e["p_hochberg"].number()), kAdjAbs);
      }
    } else {
      EXPECT_REL(x.p_value, e["p_unadjusted_upper_tail"].number(), 1e-6);
    }
  }
}

TEST(StatsOracle, LinconHolmAndHochberg) {
  int compared = 0, errors = 0;
  for (const OracleCase& c : load_oracle_cases()) {
    SCOPED_TRACE(c.name);
    const std::vector<Sample> groups = load(c);
    const Json& o = c.json["lincon"];
    if (o.has("error") && !o["error"].is_null()) {
      const std::string want = o["error"].str;
      try {
        lincon(groups,
               {c.json["tr"].number(), c.json["alpha"].number(), Adjust::holm, CritMethod::wrs2});
        ADD_FAILURE() << "expected an error like WRS2's: " << want;
      } catch (const InputError& e) {
        const std::string msg = e.what();
        // WRS2's own message where it has one; R's "missing value" (NaN df) has no
        // statistical content, so there efference names the groups instead.
        if (want.find("degrees of freedom") != std::string::npos) {
          EXPECT_NE(msg.find(want), std::string::npos) << msg;
        }
        EXPECT_NE(msg.find("'" + groups[0].label + "'"), std::string::npos) << msg;
      }
      ++errors;
      continue;
    }
    compare_lincon(c, groups, Adjust::holm);
    compare_lincon(c, groups, Adjust::hochberg);
    ++compared;
  }
  EXPECT_GT(compared, 0);
  EXPECT_GT(errors, 0);
}

TEST(StatsOracle, Yuen) {
  int compared = 0, errors = 0;
  for (const OracleCase& c : load_oracle_cases()) {
    if (!c.json.has("yuen")) continue;
    SCOPED_TRACE(c.name);
    const std::vector<Sample> groups = load(c);
    ASSERT_EQ(groups.size(), 2u);
    const double tr = c.json["tr"].number(), alpha = c.json["alpha"].number();
    const Json& o = c.json["yuen"];
    if (std::isnan(o["df"].number())) {  // both groups constant: WRS2 NaN, efference error
      EXPECT_THROW(yuen(groups[0], groups[1], tr, alpha), InputError);
      ++errors;
      continue;
    }
    const double tol = stat_tol(c.json);
    const YuenResult r = yuen(groups[0], groups[1], tr, alpha);
    EXPECT_REL(r.Tn, o["Tn"].number(), tol);
    EXPECT_REL(r.df, o["df"].number(), kRel);
    EXPECT_REL(r.diff, o["diff"].number(), tol);
    EXPECT_REL(r.se, o["se"].number(), kRel);
    const double scale = std::abs(r.diff) + (r.ci_upper - r.diff);
    EXPECT_SCALED(r.ci_lower, o["ci_lower"].number(), tol, scale);
    EXPECT_SCALED(r.ci_upper, o["ci_upper"].number(), tol, scale);
    if (tol == kRel) expect_p(r.p_value, o["p_value"], o["p_value_upper_tail"]);
    // J = 2: t1way's F is Tn^2 with df2 = Yuen's df.
    if (c.json["t1way"].has("F")) {
      const T1wayResult t = t1way(groups, tr);
      EXPECT_REL(t.F, r.Tn * r.Tn, 1e-12);
      EXPECT_REL(t.df2, r.df, 1e-12);
    }
    if (c.json.has("welch_t_test")) {  // tr = 0: R's t.test(var.equal = FALSE), signed t
      const Json& w = c.json["welch_t_test"];
      EXPECT_REL(r.diff / r.se, w["t"].number(), kRel);
      EXPECT_REL(r.df, w["df"].number(), kRel);
      EXPECT_SCALED(r.ci_lower, w["ci_lower"].number(), kRel, scale);
      EXPECT_SCALED(r.ci_upper, w["ci_upper"].number(), kRel, scale);
    }
    ++compared;
  }
  EXPECT_GT(compared, 0);
  EXPECT_GT(errors, 0);
}

}  // namespace
}  // namespace efference::stats
