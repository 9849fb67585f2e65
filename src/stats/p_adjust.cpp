// R's p.adjust for "holm" and "hochberg" (ties keep their input order, as R's order()).
#include <algorithm>
#include <numeric>

#include "core/error.hpp"
#include "stats/stats.hpp"

namespace efference::stats {

std::vector<double> p_adjust(std::span<const double> p, Adjust method) {
  const std::size_t n = p.size();
  std::vector<std::size_t> o(n);
  std::iota(o.begin(), o.end(), 0);
  std::vector<double> out(n);
  if (method == Adjust::holm) {
    // Ascending: adj(i) = min(1, max_{i' <= i} (n - i' + 1) p(i')).
    std::stable_sort(o.begin(), o.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
    double run = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      run = std::max(run, static_cast<double>(n - i) * p[o[i]]);
      out[o[i]] = std::min(1.0, run);
    }
  } else {
    // Descending: adj(i) = min(1, min_{i' >= i} (n - i' + 1) p(i')).
    std::stable_sort(o.begin(), o.end(), [&](std::size_t a, std::size_t b) { return p[a] > p[b]; });
    double run = 1.0;
    for (std::size_t k = 0; k < n; ++k) {  // k-th largest has rank n - k, multiplier k + 1
      run = std::min(run, static_cast<double>(k + 1) * p[o[k]]);
      out[o[k]] = std::min(1.0, run);
    }
  }
  return out;
}

Adjust parse_adjust(const std::string& name) {
  if (name == "holm") return Adjust::holm;
  if (name == "hochberg") return Adjust::hochberg;
  throw UsageError("--adjust must be holm or hochberg, got '" + name + "'");
}

const char* adjust_name(Adjust a) { return a == Adjust::holm ? "holm" : "hochberg"; }

}  // namespace efference::stats
