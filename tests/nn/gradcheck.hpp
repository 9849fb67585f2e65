#pragma once
// Central-difference gradient checking shared by the layer and model checks (double).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace efference::nn::test {

// |a-n| / max(|a|+|n|, 1e-8); entries whose difference is below `atol` (the rounding noise
// of a double central difference, eps*|f|/h) pass as well.
inline double rel_error(double a, double n) {
  return std::fabs(a - n) / std::max(std::fabs(a) + std::fabs(n), 1e-8);
}

// Checks d f / d x[i] for the given indices; x is perturbed in place and restored. A step
// that straddles a ReLU or max-pool kink (whole-model checks move thousands of
// pre-activations at once) is retried with h/10 and h/100: a kink at distance d only
// disturbs steps larger than d, while a wrong analytic gradient fails at every h.
inline void check_entries(const std::string& what, std::vector<double>& x,
                          const std::vector<std::size_t>& idx, const std::vector<double>& analytic,
                          const std::function<double()>& f, double tol, double atol,
                          double h = 1e-6) {
  double worst = 0;
  for (std::size_t i : idx) {
    const double keep = x[i], a = analytic[i];
    double num = 0, rel = 0;
    bool ok = false;
    for (int attempt = 0; attempt < 3 && !ok; ++attempt) {
      const double hh = h * std::pow(0.1, attempt);
      x[i] = keep + hh;
      const double fp = f();
      x[i] = keep - hh;
      const double fm = f();
      x[i] = keep;
      num = (fp - fm) / (2 * hh);
      rel = rel_error(a, num);
      ok = rel < tol || std::fabs(a - num) <= atol * (h / hh);  // rounding floor grows as 1/h
    }
    worst = std::max(worst, rel);
    EXPECT_TRUE(ok) << what << "[" << i << "]: analytic " << a << " numeric " << num << " rel "
                    << rel;
  }
  std::printf("%-34s worst rel %.2e\n", what.c_str(), worst);
}

}  // namespace efference::nn::test
