// Trimmed mean and Winsorized variance with R's own summation, so results agree with WRS2 to
// the last bits: R adds up in long double and corrects the mean with a second pass
// (summary.c real_mean, cov.c MEAN); var() works on long double deviations.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "stats/stats.hpp"

namespace efference::stats {
namespace {

void check_tr(double tr) {
  if (!(tr >= 0.0 && tr < 0.5))
    throw InputError("trimming level tr = " + std::to_string(tr) + " must be in [0, 0.5)");
}

// R's mean(): long double sum, divide, add the mean residual (second pass).
long double r_mean_ld(std::span<const double> x) {
  long double s = 0.0L;
  for (double v : x) s += v;
  s /= static_cast<long double>(x.size());
  if (std::isfinite(static_cast<double>(s))) {
    long double t = 0.0L;
    for (double v : x) t += (v - s);
    s += t / static_cast<long double>(x.size());
  }
  return s;
}

// R's var() (cov.c cov_complete1): the mean as above rounded to double, then deviations and
// their products in long double.
double r_var(std::span<const double> x) {
  const long double m = static_cast<double>(r_mean_ld(x));
  long double sum = 0.0L;
  for (double v : x) {
    const long double dv = v - m;
    sum += dv * dv;
  }
  return static_cast<double>(sum / static_cast<long double>(x.size() - 1));
}

std::size_t trim_count(std::size_t n, double tr) {
  // floor(tr*n) in double, as R computes it.
  return static_cast<std::size_t>(std::floor(tr * static_cast<double>(n)));
}

// The sorted sample with the g lowest values set to x(g+1) and the g highest to x(n-g).
std::vector<double> winsorized(std::span<const double> x, double tr) {
  std::vector<double> y(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  const std::size_t g = trim_count(y.size(), tr);
  const double lo = y[g], hi = y[y.size() - 1 - g];
  for (double& v : y) v = std::clamp(v, lo, hi);
  return y;
}

}  // namespace

double trimmed_mean(std::span<const double> x, double tr) {
  check_tr(tr);
  if (x.empty()) throw InputError("trimmed mean of an empty sample");
  std::vector<double> y(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  const std::size_t g = trim_count(y.size(), tr);
  return static_cast<double>(r_mean_ld(std::span<const double>(y).subspan(g, y.size() - 2 * g)));
}

double winsorized_variance(std::span<const double> x, double tr) {
  check_tr(tr);
  if (x.size() < 2) throw InputError("Winsorized variance needs at least 2 values");
  return r_var(winsorized(x, tr));
}

GroupSummary summarize(const Sample& s, double tr) {
  check_tr(tr);
  const std::size_t n = s.values.size();
  if (n < 2)
    throw InputError("group '" + s.label + "' has " + std::to_string(n) +
                     " value(s); every group needs at least 2");
  for (double v : s.values)
    if (!std::isfinite(v)) throw InputError("group '" + s.label + "' contains a non-finite value");
  GroupSummary r;
  r.label = s.label;
  r.n = n;
  r.g = trim_count(n, tr);
  r.h = n - 2 * r.g;
  if (r.h < 2)
    throw InputError("group '" + s.label + "': trimming " + std::to_string(r.g) +
                     " values from each end of " + std::to_string(n) +
                     " leaves fewer than 2; lower tr");
  r.trimmed_mean = trimmed_mean(s.values, tr);
  const std::vector<double> w = winsorized(s.values, tr);
  r.winsorized_variance = r_var(w);
  r.winsorized_mean = static_cast<double>(r_mean_ld(w));
  const double h = static_cast<double>(r.h);
  r.d = (static_cast<double>(n - 1) * r.winsorized_variance) / (h * (h - 1.0));
  r.mean = static_cast<double>(r_mean_ld(s.values));
  r.sd = std::sqrt(r_var(s.values));
  return r;
}

}  // namespace efference::stats
