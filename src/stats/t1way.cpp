// WRS2 t1way, in WRS2's order of operations (w = h(h-1) / ((n-1) s2_w); sums in long
// double like R's sum()).
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "stats/scale.hpp"
#include "stats/stats.hpp"

namespace efference::stats {

T1wayResult t1way(const std::vector<Sample>& input, double tr) {
  const std::size_t J = input.size();
  if (J < 2) throw InputError("t1way needs at least 2 groups, got " + std::to_string(J));
  const int k = detail::rescale_exponent(input);
  const std::vector<Sample> groups = detail::rescaled(input, k);
  T1wayResult r;
  r.tr = tr;
  for (const Sample& s : groups) r.groups.push_back(summarize(s, tr));
  std::vector<double> w(J), xbar(J), h(J);
  for (std::size_t j = 0; j < J; ++j) {
    const GroupSummary& g = r.groups[j];
    if (g.winsorized_variance == 0.0)
      throw InputError(
          "Standard error cannot be computed because of Winsorized variance of 0 (e.g., due "
          "to ties). Try do decrease the trimming level. (group '" +
          g.label + "')");
    h[j] = static_cast<double>(g.h);
    w[j] = h[j] * (h[j] - 1.0) / (static_cast<double>(g.n - 1) * g.winsorized_variance);
    xbar[j] = g.trimmed_mean;
  }
  long double su = 0, swx = 0;
  for (std::size_t j = 0; j < J; ++j) {
    su += w[j];
    swx += w[j] * xbar[j];
  }
  const double u = static_cast<double>(su);
  const double xtil = static_cast<double>(swx) / u;
  long double sa = 0, ss = 0;
  for (std::size_t j = 0; j < J; ++j) {
    const double dev = xbar[j] - xtil;
    sa += w[j] * (dev * dev);
    const double q = 1.0 - w[j] / u;
    ss += q * q / (h[j] - 1.0);
  }
  const double Jd = static_cast<double>(J);
  const double S = static_cast<double>(ss);
  // w scales as 1 / x^2, the weighted mean as x; A, B, F and the df do not change.
  r.u = std::ldexp(u, 2 * k);
  r.xtilde = std::ldexp(xtil, -k);
  for (GroupSummary& g : r.groups) detail::unscale(g, k);
  r.A = static_cast<double>(sa) / (Jd - 1.0);
  r.B = 2.0 * (Jd - 2.0) * S / (Jd * Jd - 1.0);
  r.F = r.A / (r.B + 1.0);
  r.df1 = Jd - 1.0;
  r.df2 = 1.0 / (3.0 * S / (Jd * Jd - 1.0));
  r.p_value = f_upper_tail(r.F, r.df1, r.df2);
  return r;
}

}  // namespace efference::stats
