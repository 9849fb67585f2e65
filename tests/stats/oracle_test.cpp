// Every case in tests/data/stats-oracle (WRS2 1.1-7 in R 4.2.2), and in ../shared/stats-oracle
// where that exists, matched to the README's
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
using testing::number;
using testing::OracleCase;

constexpr double kRel = 1e-12;
constexpr double kPAbs = 1e-15;
constexpr double kAdjAbs = 1e-14;

// The README allows 1e-6 on its ill-conditioned case (means near 1e6 that differ by 1e-3),
// recognised here by its conditioning rather than its name.
double stat_tol(const Json& j) {
  return testing::mean_conditioning(j.at("per_group")) > 1e6 ? 1e-6 : kRel;
}

std::vector<Sample> load(const OracleCase& c) {
  std::vector<Sample> g = read_groups_csv(c.csv);
  const Json& labels = c.json.at("groups");
  EXPECT_EQ(g.size(), labels.size());
  for (std::size_t i = 0; i < g.size() && i < labels.size(); ++i)
    EXPECT_EQ(g[i].label, labels.at(i).get<std::string>());
  return g;
}

#define EXPECT_REL(a, b, tol) \
  EXPECT_PRED3([](double x, double y, double t) { return close_rel(x, y, t); }, a, b, tol)
#define EXPECT_SCALED(a, b, tol, scale)                                                            \
  EXPECT_PRED4([](double x, double y, double t, double s) { return close_rel(x, y, t, s); }, a, b, \
               tol, scale)

// Our p (upper tail) against both of the oracle's p-values.
void expect_p(double ours, const Json& wrs2, const Json& upper) {
  EXPECT_LE(std::abs(ours - number(wrs2)), kPAbs) << "WRS2 1 - cdf";
  EXPECT_REL(ours, number(upper), kRel);
}

std::size_t count_cases(const std::vector<OracleCase>& cs, const char* key) {
  std::size_t n = 0;
  for (const auto& c : cs) n += c.json.contains(key);
  return n;
}

TEST(StatsOracle, FindsTheReferenceCases) {
  const auto cases = load_oracle_cases();
  // The 23 cases kept in the repository always run; extra ones in ../shared (team machines)
  // in the same format only add to them.
  std::size_t in_repository = 0;
  for (const auto& c : cases) in_repository += c.in_repository;
  EXPECT_EQ(in_repository, 23u);
  EXPECT_GE(cases.size(), 23u);
  EXPECT_EQ(count_cases(cases, "per_group"), cases.size());
}

TEST(StatsOracle, PerGroupQuantities) {
  for (const OracleCase& c : load_oracle_cases()) {
    SCOPED_TRACE(c.name);
    const std::vector<Sample> groups = load(c);
    const double tr = number(c.json.at("tr"));
    const Json& pg = c.json.at("per_group");
    for (std::size_t j = 0; j < groups.size(); ++j) {
      const GroupSummary s = summarize(groups[j], tr);
      EXPECT_EQ(static_cast<double>(s.n), number(pg.at("n").at(j)));
      EXPECT_EQ(static_cast<double>(s.g), number(pg.at("g").at(j)));
      EXPECT_EQ(static_cast<double>(s.h), number(pg.at("h").at(j)));
      EXPECT_REL(s.trimmed_mean, number(pg.at("trimmed_mean").at(j)), kRel);
      EXPECT_REL(s.winsorized_variance, number(pg.at("winsorized_variance").at(j)), kRel);
      EXPECT_REL(s.winsorized_mean, number(pg.at("winsorized_mean").at(j)), kRel);
      EXPECT_REL(s.d, number(pg.at("d").at(j)), kRel);
      EXPECT_REL(trimmed_mean(groups[j].values, tr), number(pg.at("trimmed_mean").at(j)), kRel);
    }
  }
}

TEST(StatsOracle, T1way) {
  int compared = 0, errors = 0;
  for (const OracleCase& c : load_oracle_cases()) {
    SCOPED_TRACE(c.name);
    const std::vector<Sample> groups = load(c);
    const double tr = number(c.json.at("tr"));
    const Json& o = c.json.at("t1way");
    if (o.contains("error") && !o.at("error").is_null()) {
      try {
        t1way(groups, tr);
        ADD_FAILURE() << "expected WRS2's error: " << o.at("error").get<std::string>();
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(o.at("error").get<std::string>()), std::string::npos)
            << e.what();
      }
      ++errors;
      continue;
    }
    const double tol = stat_tol(c.json);
    const T1wayResult r = t1way(groups, tr);
    EXPECT_REL(r.F, number(o.at("F")), tol);
    EXPECT_EQ(r.df1, number(o.at("df1")));
    EXPECT_REL(r.df2, number(o.at("df2")), kRel);
    EXPECT_REL(r.u, number(o.at("u")), kRel);
    EXPECT_REL(r.xtilde, number(o.at("xtilde")), kRel);
    EXPECT_REL(r.A, number(o.at("A")), tol);
    EXPECT_REL(r.B, number(o.at("B")), kRel);
    if (tol == kRel) {
      expect_p(r.p_value, o.at("p_value"), o.at("p_value_upper_tail"));
    } else {
      EXPECT_LE(std::abs(r.p_value - number(o.at("p_value_upper_tail"))),
                1e-6 * number(o.at("p_value_upper_tail")) + kPAbs);
    }
    if (c.json.contains("welch_oneway_test")) {  // tr = 0: Welch's ANOVA as R's oneway.test
      const Json& w = c.json.at("welch_oneway_test");
      EXPECT_REL(r.F, number(w.at("F")), kRel);
      EXPECT_REL(r.df2, number(w.at("df2")), kRel);
      EXPECT_REL(r.p_value, number(w.at("p_value")), kRel);
    }
    ++compared;
  }
  EXPECT_GT(compared, 0);
  EXPECT_GT(errors, 0);
}

void compare_lincon(const OracleCase& c, const std::vector<Sample>& groups, Adjust adjust) {
  const double tr = number(c.json.at("tr")), alpha = number(c.json.at("alpha"));
  const Json& o = c.json.at("lincon");
  const LinconResult r = lincon(groups, {tr, alpha, adjust, CritMethod::wrs2});
  const Json& cmp = o.at("comparisons");
  ASSERT_EQ(r.comparisons.size(), cmp.size());
  const std::size_t C = r.comparisons.size();
  // Where WRS2 runs its Monte Carlo (more than 28 pairs), its crit is not reproducible
  // outside R; efference uses the numeric SMM quantile there, checked separately.
  std::string src = o.contains("crit_source") ? o.at("crit_source").get<std::string>() : "";
  const bool monte_carlo =
      C > 28 || src.find("smmval") != std::string::npos || src.find("Monte") != std::string::npos;
  const double tol = stat_tol(c.json);
  for (std::size_t i = 0; i < C; ++i) {
    SCOPED_TRACE("pair " + std::to_string(i));
    const Comparison& x = r.comparisons[i];
    const Json& e = cmp.at(i);
    EXPECT_EQ(static_cast<double>(x.index1 + 1), number(e.at("index1")));
    EXPECT_EQ(static_cast<double>(x.index2 + 1), number(e.at("index2")));
    EXPECT_EQ(x.group1, e.at("group1").get<std::string>());
    EXPECT_EQ(x.group2, e.at("group2").get<std::string>());
    EXPECT_REL(x.psihat, number(e.at("psihat")), tol);
    EXPECT_REL(x.se, number(e.at("se")), kRel);
    EXPECT_REL(x.t, number(e.at("test_abs")), tol);
    EXPECT_REL(x.df, number(e.at("df")), kRel);
    if (!monte_carlo) {
      EXPECT_REL(x.crit, number(e.at("crit")), kRel);
      // Scale: the two terms of psihat -/+ crit*se, since a bound near 0 cancels them.
      const double scale = std::abs(x.psihat) + x.crit * x.se;
      EXPECT_SCALED(x.ci_lower, number(e.at("ci_lower")), tol, scale);
      EXPECT_SCALED(x.ci_upper, number(e.at("ci_upper")), tol, scale);
    } else {
      EXPECT_DOUBLE_EQ(x.crit, smm_quantile(1.0 - alpha, static_cast<int>(C), x.df));
    }
    if (tol == kRel) {
      expect_p(x.p_value, e.at("p_unadjusted"), e.at("p_unadjusted_upper_tail"));
      if (adjust == Adjust::holm) {
        EXPECT_LE(std::abs(x.p_adjusted - number(e.at("p_holm_from_upper_tail"))), kAdjAbs);
        EXPECT_LE(std::abs(x.p_adjusted - number(e.at("p_holm"))), kAdjAbs);
      } else {
        EXPECT_LE(std::abs(x.p_adjusted - number(e.at("p_hochberg"))), kAdjAbs);
      }
    } else {
      EXPECT_REL(x.p_value, number(e.at("p_unadjusted_upper_tail")), 1e-6);
    }
  }
}

TEST(StatsOracle, LinconHolmAndHochberg) {
  int compared = 0, errors = 0;
  for (const OracleCase& c : load_oracle_cases()) {
    SCOPED_TRACE(c.name);
    const std::vector<Sample> groups = load(c);
    const Json& o = c.json.at("lincon");
    if (o.contains("error") && !o.at("error").is_null()) {
      const std::string want = o.at("error").get<std::string>();
      try {
        lincon(groups, {number(c.json.at("tr")), number(c.json.at("alpha")), Adjust::holm,
                        CritMethod::wrs2});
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
    if (!c.json.contains("yuen")) continue;
    SCOPED_TRACE(c.name);
    const std::vector<Sample> groups = load(c);
    ASSERT_EQ(groups.size(), 2u);
    const double tr = number(c.json.at("tr")), alpha = number(c.json.at("alpha"));
    const Json& o = c.json.at("yuen");
    if (std::isnan(number(o.at("df")))) {  // both groups constant: WRS2 NaN, efference error
      EXPECT_THROW(yuen(groups[0], groups[1], tr, alpha), InputError);
      ++errors;
      continue;
    }
    const double tol = stat_tol(c.json);
    const YuenResult r = yuen(groups[0], groups[1], tr, alpha);
    EXPECT_REL(r.Tn, number(o.at("Tn")), tol);
    EXPECT_REL(r.df, number(o.at("df")), kRel);
    EXPECT_REL(r.diff, number(o.at("diff")), tol);
    EXPECT_REL(r.se, number(o.at("se")), kRel);
    const double scale = std::abs(r.diff) + (r.ci_upper - r.diff);
    EXPECT_SCALED(r.ci_lower, number(o.at("ci_lower")), tol, scale);
    EXPECT_SCALED(r.ci_upper, number(o.at("ci_upper")), tol, scale);
    if (tol == kRel) expect_p(r.p_value, o.at("p_value"), o.at("p_value_upper_tail"));
    // J = 2: t1way's F is Tn^2 with df2 = Yuen's df.
    if (c.json.at("t1way").contains("F")) {
      const T1wayResult t = t1way(groups, tr);
      EXPECT_REL(t.F, r.Tn * r.Tn, 1e-12);
      EXPECT_REL(t.df2, r.df, 1e-12);
    }
    if (c.json.contains("welch_t_test")) {  // tr = 0: R's t.test(var.equal = FALSE), signed t
      const Json& w = c.json.at("welch_t_test");
      EXPECT_REL(r.diff / r.se, number(w.at("t")), kRel);
      EXPECT_REL(r.df, number(w.at("df")), kRel);
      EXPECT_SCALED(r.ci_lower, number(w.at("ci_lower")), kRel, scale);
      EXPECT_SCALED(r.ci_upper, number(w.at("ci_upper")), kRel, scale);
    }
    ++compared;
  }
  EXPECT_GT(compared, 0);
  EXPECT_GT(errors, 0);
}

}  // namespace
}  // namespace efference::stats
