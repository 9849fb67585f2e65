// Yuen's two-sample trimmed t and WRS2 lincon (Yuen's test on every pair, familywise
// adjusted p, simultaneous intervals from the Studentized maximum modulus distribution).
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <boost/math/distributions/students_t.hpp>

#include "core/error.hpp"
#include "stats/scale.hpp"
#include "stats/stats.hpp"

namespace efference::stats {
namespace {

struct PairStat {
  double diff, se, t, df, p;
};

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// Welch-type df and the two-sided upper-tail p of |diff| / se. A group with d = 0 (constant
// after Winsorizing) is allowed, as in WRS2: df is then h_other - 1.
PairStat pair_stat(const GroupSummary& a, const GroupSummary& b) {
  if (a.d == 0.0 && b.d == 0.0)
    throw InputError("groups '" + a.label + "' and '" + b.label +
                     "' both have Winsorized variance 0 (constant after trimming), so the "
                     "standard error is 0 and the degrees of freedom are undefined; try a lower "
                     "trimming level");
  PairStat s;
  s.diff = a.trimmed_mean - b.trimmed_mean;
  const double q = a.d + b.d;
  s.se = std::sqrt(q);
  s.t = std::abs(s.diff) / s.se;
  s.df = (q * q) / ((a.d * a.d) / (static_cast<double>(a.h) - 1.0) +
                    (b.d * b.d) / (static_cast<double>(b.h) - 1.0));
  const boost::math::students_t dist(s.df);
  s.p = s.t > 0.0 ? 2.0 * boost::math::cdf(boost::math::complement(dist, s.t)) : 1.0;
  return s;
}

double t_crit(double df, double alpha) {
  const boost::math::students_t dist(df);
  return boost::math::quantile(boost::math::complement(dist, alpha / 2.0));
}

void check_alpha(double alpha) {
  if (!(alpha > 0.0 && alpha < 1.0))
    throw InputError("alpha = " + fmt(alpha) + " must be in (0, 1)");
}

std::vector<GroupSummary> summarize_all(const std::vector<Sample>& groups, double tr) {
  std::vector<GroupSummary> out;
  out.reserve(groups.size());
  for (const Sample& s : groups) out.push_back(summarize(s, tr));
  return out;
}

}  // namespace

YuenResult yuen(const Sample& a, const Sample& b, double tr, double alpha) {
  check_alpha(alpha);
  const std::vector<Sample> input{a, b};
  const int k = detail::rescale_exponent(input);
  YuenResult r;
  r.tr = tr;
  r.alpha = alpha;
  r.groups = summarize_all(detail::rescaled(input, k), tr);
  const PairStat s = pair_stat(r.groups[0], r.groups[1]);
  r.Tn = s.t;
  r.df = s.df;
  r.p_value = s.p;
  r.diff = s.diff;
  r.se = s.se;
  const double crit = t_crit(s.df, alpha);
  r.ci_lower = s.diff - crit * s.se;
  r.ci_upper = s.diff + crit * s.se;
  for (double* v : {&r.diff, &r.se, &r.ci_lower, &r.ci_upper}) *v = std::ldexp(*v, -k);
  for (GroupSummary& g : r.groups) detail::unscale(g, k);
  return r;
}

LinconResult lincon(const std::vector<Sample>& groups, const LinconOptions& opt) {
  check_alpha(opt.alpha);
  const std::size_t J = groups.size();
  if (J < 2) throw InputError("lincon needs at least 2 groups, got " + std::to_string(J));
  if (J > kLinconMaxGroups)
    throw InputError("lincon compares at most " + std::to_string(kLinconMaxGroups) +
                     " groups (every one of the J(J-1)/2 pairs needs its own critical value), "
                     "got " +
                     std::to_string(J));
  LinconResult r;
  r.options = opt;
  const int scale = detail::rescale_exponent(groups);
  r.groups = summarize_all(detail::rescaled(groups, scale), opt.tr);
  const int C = static_cast<int>(J * (J - 1) / 2);
  const bool table = opt.crit == CritMethod::wrs2 && smmcrit_wrs2_covers(C, opt.alpha);
  if (table)
    r.crit_source =
        C == 1 ? "qt(1 - alpha/2, df)"
               : "WRS2 smmcrit table (alpha=" + fmt(opt.alpha) + "), linear interpolation in 1/df";
  else
    r.crit_source = "Studentized maximum modulus quantile, numeric (C=" + std::to_string(C) +
                    ", alpha=" + fmt(opt.alpha) + ")";
  // The critical value depends on a pair only through its df: one quantile per distinct df.
  std::map<double, double> crit_of_df;
  const auto crit = [&](double df) {
    const auto [it, fresh] = crit_of_df.try_emplace(df, 0.0);
    if (fresh)
      it->second = table ? smmcrit_wrs2(df, C, opt.alpha) : smm_quantile(1.0 - opt.alpha, C, df);
    return it->second;
  };
  std::vector<double> p;
  for (std::size_t j = 0; j < J; ++j)
    for (std::size_t k = j + 1; k < J; ++k) {
      const GroupSummary &a = r.groups[j], &b = r.groups[k];
      const PairStat s = pair_stat(a, b);
      // WRS2's smmcrit refuses df < 2; the intervals would be meaningless there anyway.
      if (!(s.df >= 2.0))
        throw InputError("pair '" + a.label + "' vs '" + b.label + "': degrees of freedom " +
                         fmt(s.df) +
                         " < 2 (The degrees of freedom must be greater than or equal to 2); "
                         "groups need more values after trimming");
      Comparison c;
      c.index1 = j;
      c.index2 = k;
      c.group1 = a.label;
      c.group2 = b.label;
      c.psihat = s.diff;
      c.se = s.se;
      c.t = s.t;
      c.df = s.df;
      c.crit = crit(s.df);
      c.ci_lower = s.diff - c.crit * s.se;
      c.ci_upper = s.diff + c.crit * s.se;
      for (double* v : {&c.psihat, &c.se, &c.ci_lower, &c.ci_upper}) *v = std::ldexp(*v, -scale);
      c.p_value = s.p;
      p.push_back(s.p);
      r.comparisons.push_back(std::move(c));
    }
  const std::vector<double> adj = p_adjust(p, opt.adjust);
  for (std::size_t i = 0; i < adj.size(); ++i) r.comparisons[i].p_adjusted = adj[i];
  for (GroupSummary& g : r.groups) detail::unscale(g, scale);
  return r;
}

}  // namespace efference::stats
