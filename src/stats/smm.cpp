// The Studentized maximum modulus distribution computed from its definition, so lincon's
// intervals work for any number of pairs and any alpha (WRS2 interpolates a two-decimal
// table, and for more than 28 pairs runs a Monte Carlo of a different statistic).
//
// With Z_1..Z_C iid N(0,1) and s = chi_nu / sqrt(nu) independent of them,
//   P(max |Z_i| <= c s) = E_s[ P(|Z| <= c s)^C ] = int_0^inf [2 Phi(c s) - 1]^C f_s(s) ds,
// where s^2 = Y / nu, Y ~ chi^2_nu, so f_s(s) = f_Y(nu s^2) * 2 nu s.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/math/tools/roots.hpp>

#include "core/error.hpp"
#include "stats/stats.hpp"

namespace efference::stats {

namespace {

// Absolute error target of the whole integral (a probability, so at most 1).
constexpr double kAbsTol = 1e-15;
constexpr int kMaxDepth = 12;

// Adaptive 31-point Gauss-Kronrod with an absolute target split over the subintervals.
// (Boost's adaptive integrate asks every piece for 1e-13 of its own value, so the far tails,
// worth 1e-20 of the total, were refined to the last level: 250,000 integrand calls for one
// quantile at 4950 pairs, where this needs a few thousand.)
template <class F>
double integrate_abs(const F& f, double a, double b, double tol, int depth) {
  double err = 0.0;
  const double v =
      boost::math::quadrature::gauss_kronrod<double, 31>::integrate(f, a, b, 0, 0.0, &err);
  // Without refinement Boost reports the error of the rule on [-1, 1], before the change of
  // variable to [a, b].
  // Boost floors its estimate at 2 eps |value|: a target below that is met by rounding.
  const double e = err * 0.5 * (b - a);
  if (e <= tol || e <= 4.0 * std::numeric_limits<double>::epsilon() * std::fabs(v) || depth == 0)
    return v;
  const double m = 0.5 * (a + b);
  return integrate_abs(f, a, m, tol / 2, depth - 1) + integrate_abs(f, m, b, tol / 2, depth - 1);
}

// The cdf at many c for one (C, nu), as a root search needs it. The chi density does not
// depend on c and costs a gamma-function prefix per node; the rule visits the same nodes for
// every c of one nu (only the depth differs), so each node's density is computed once.
class SmmCdf {
 public:
  SmmCdf(int C, double nu) : C_(C), nu_(nu) {
    if (C < 1) throw InputError("SMM: the number of comparisons must be >= 1");
    if (!(nu >= 1.0))
      throw InputError("SMM: degrees of freedom must be >= 1, got " + std::to_string(nu));
    if (std::isinf(nu)) return;
    chi2_ = Chi2(nu);
    // s concentrates around its mode sqrt((nu-1)/nu) with spread about 1/sqrt(2 nu): split
    // there so each piece is smooth and the narrow peak of large nu is not missed. Beyond
    // 20 spreads (or s = 20 for small nu) the chi density is below 1e-80.
    const double mode = std::sqrt((nu - 1.0) / nu);
    const double sd = 1.0 / std::sqrt(2.0 * nu);
    const double lo = std::max(0.0, mode - 20.0 * sd);
    const double hi = mode + std::max(20.0 * sd, 20.0);
    cuts_ = {lo,
             std::max(lo, mode - 4 * sd),
             std::max(lo, mode - sd),
             mode,
             mode + sd,
             mode + 4 * sd,
             mode + 12 * sd,
             hi};
  }

  double operator()(double c) {
    if (!(c > 0.0)) return 0.0;
    const double rt2 = std::sqrt(2.0);
    if (std::isinf(nu_)) return erf_power(c / rt2);
    if (std::isinf(c)) return 1.0;
    const auto integrand = [&](double s) {
      if (s <= 0.0) return 0.0;
      const double fs = density(s);
      if (fs == 0.0) return 0.0;
      return erf_power(c * s / rt2) * fs;
    };
    const double piece_tol = kAbsTol / static_cast<double>(cuts_.size() - 1);
    double total = 0.0;
    for (std::size_t i = 0; i + 1 < cuts_.size(); ++i) {
      if (cuts_[i + 1] <= cuts_[i]) continue;
      total += integrate_abs(integrand, cuts_[i], cuts_[i + 1], piece_tol, kMaxDepth);
    }
    return std::min(total, 1.0);
  }

 private:
  // erf(x)^C. Near 1 erf(x) is a staircase of ulps, and its C-th power one of steps of
  // C * 1.1e-16 (5e-13 at 4950 pairs) that no quadrature error estimate gets below its
  // target; from erfc the power is smooth (and more accurate).
  double erf_power(double x) const {
    if (x < 1.0) return std::pow(std::erf(x), C_);
    return std::exp(static_cast<double>(C_) * std::log1p(-std::erfc(x)));
  }

  double density(double s) {
    const auto [it, fresh] = density_.try_emplace(s, 0.0);
    if (fresh) it->second = boost::math::pdf(chi2_, nu_ * s * s) * 2.0 * nu_ * s;
    return it->second;
  }

  int C_;
  double nu_;
  // Boost evaluates in long double by default; in double the density is as accurate for
  // this purpose and four times cheaper.
  using Chi2 = boost::math::chi_squared_distribution<
      double, boost::math::policies::policy<boost::math::policies::promote_double<false>>>;
  Chi2 chi2_{1.0};
  std::vector<double> cuts_;
  std::unordered_map<double, double> density_;
};

}  // namespace

double smm_cdf(double c, int C, double nu) { return SmmCdf(C, nu)(c); }

double smm_quantile(double p, int C, double nu) {
  if (!(p > 0.0 && p < 1.0)) throw InputError("SMM quantile: p must be in (0, 1)");
  SmmCdf cdf(C, nu);
  auto f = [&](double c) { return cdf(c) - p; };
  // The quantile lies above that of nu = infinity, erf(c / sqrt 2)^C = p, and is finite for
  // nu >= 1; widen upwards until the bracket holds it.
  double a = std::sqrt(2.0) * boost::math::erf_inv(std::pow(p, 1.0 / C)), b = 2.0 * a;
  if (std::isinf(nu)) return a;
  while (f(b) < 0.0) {
    a = b;
    b *= 2.0;
    if (b > 1e8) throw InputError("SMM quantile: no finite root (nu too small?)");
  }
  if (f(a) >= 0.0) return a;
  std::uintmax_t iters = 200;
  const auto r = boost::math::tools::toms748_solve(
      f, a, b, boost::math::tools::eps_tolerance<double>(std::numeric_limits<double>::digits - 3),
      iters);
  return 0.5 * (r.first + r.second);
}

}  // namespace efference::stats
