// The Studentized maximum modulus distribution computed from its definition, so lincon's
// intervals work for any number of pairs and any alpha (WRS2 interpolates a two-decimal
// table, and for more than 28 pairs runs a Monte Carlo of a different statistic).
//
// With Z_1..Z_C iid N(0,1) and s = chi_nu / sqrt(nu) independent of them,
//   P(max |Z_i| <= c s) = E_s[ P(|Z| <= c s)^C ] = int_0^inf [2 Phi(c s) - 1]^C f_s(s) ds,
// where s^2 = Y / nu, Y ~ chi^2_nu, so f_s(s) = f_Y(nu s^2) * 2 nu s.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/math/tools/roots.hpp>

#include "core/error.hpp"
#include "stats/stats.hpp"

namespace efference::stats {

double smm_cdf(double c, int C, double nu) {
  if (C < 1) throw InputError("SMM: the number of comparisons must be >= 1");
  if (!(nu >= 1.0))
    throw InputError("SMM: degrees of freedom must be >= 1, got " + std::to_string(nu));
  if (!(c > 0.0)) return 0.0;
  const double rt2 = std::sqrt(2.0);
  if (std::isinf(nu)) return std::pow(boost::math::erf(c / rt2), C);
  if (std::isinf(c)) return 1.0;
  const boost::math::chi_squared chi2(nu);
  auto integrand = [&](double s) {
    if (s <= 0.0) return 0.0;
    const double fs = boost::math::pdf(chi2, nu * s * s) * 2.0 * nu * s;
    if (fs == 0.0) return 0.0;
    return std::pow(boost::math::erf(c * s / rt2), C) * fs;
  };
  // s concentrates around its mode sqrt((nu-1)/nu) with spread about 1/sqrt(2 nu): split
  // there so each piece is smooth and the narrow peak of large nu is not missed. Beyond
  // 20 spreads (or s = 20 for small nu) the chi density is below 1e-80.
  const double mode = std::sqrt((nu - 1.0) / nu);
  const double sd = 1.0 / std::sqrt(2.0 * nu);
  const double lo = std::max(0.0, mode - 20.0 * sd);
  const double hi = mode + std::max(20.0 * sd, 20.0);
  const double cuts[] = {lo,
                         std::max(lo, mode - 4 * sd),
                         std::max(lo, mode - sd),
                         mode,
                         mode + sd,
                         mode + 4 * sd,
                         mode + 12 * sd,
                         hi};
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < std::size(cuts); ++i) {
    if (cuts[i + 1] <= cuts[i]) continue;
    total += boost::math::quadrature::gauss_kronrod<double, 31>::integrate(integrand, cuts[i],
                                                                           cuts[i + 1], 6, 1e-13);
  }
  return std::min(total, 1.0);
}

double smm_quantile(double p, int C, double nu) {
  if (!(p > 0.0 && p < 1.0)) throw InputError("SMM quantile: p must be in (0, 1)");
  auto f = [&](double c) { return smm_cdf(c, C, nu) - p; };
  // The quantile exceeds that of a single |Z| and is finite for nu >= 1; widen until the
  // bracket holds it.
  double a = 0.0, b = 4.0;
  while (f(b) < 0.0) {
    a = b;
    b *= 2.0;
    if (b > 1e8) throw InputError("SMM quantile: no finite root (nu too small?)");
  }
  std::uintmax_t iters = 200;
  const auto r = boost::math::tools::toms748_solve(
      f, a, b, boost::math::tools::eps_tolerance<double>(std::numeric_limits<double>::digits - 3),
      iters);
  return 0.5 * (r.first + r.second);
}

}  // namespace efference::stats
