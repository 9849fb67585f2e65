#include "stats/scale.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace efference::stats::detail {

namespace {
constexpr int kSafeExponent = 128;
}  // namespace

int rescale_exponent(const std::vector<Sample>& groups) {
  double top = 0.0;
  for (const Sample& s : groups)
    for (double v : s.values)
      if (std::isfinite(v)) top = std::max(top, std::fabs(v));
  if (top == 0.0) return 0;
  const int e = std::ilogb(top);  // top in [2^e, 2^(e+1))
  if (std::abs(e) <= kSafeExponent) return 0;
  return -(e + 1);
}

std::vector<Sample> rescaled(const std::vector<Sample>& groups, int k) {
  std::vector<Sample> out = groups;
  if (k == 0) return out;
  for (Sample& s : out)
    for (double& v : s.values) v = std::ldexp(v, k);
  return out;
}

void unscale(GroupSummary& g, int k) {
  if (k == 0) return;
  g.trimmed_mean = std::ldexp(g.trimmed_mean, -k);
  g.winsorized_mean = std::ldexp(g.winsorized_mean, -k);
  g.mean = std::ldexp(g.mean, -k);
  g.sd = std::ldexp(g.sd, -k);
  g.winsorized_variance = std::ldexp(g.winsorized_variance, -2 * k);
  g.d = std::ldexp(g.d, -2 * k);
}

}  // namespace efference::stats::detail
