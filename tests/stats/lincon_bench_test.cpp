// issue 13: lincon on 100 groups (4950 pairs, each with its own df and so its own SMM
// quantile) finishes in under 10 s. A timing, so labelled bench: not run under the
// sanitizers, which slow it several-fold.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "stats/stats.hpp"

namespace efference::stats {
namespace {

// snprintf, not "g" + std::to_string(j): GCC 12 warns falsely there (-Wrestrict).
std::string label(int j) {
  char b[16];
  std::snprintf(b, sizeof b, "g%d", j);
  return b;
}

TEST(LinconBench, HundredGroupsUnderTenSeconds) {
  std::vector<Sample> g;
  unsigned s = 1;
  for (int j = 0; j < 100; ++j) {
    Sample x{label(j), {}};
    for (int i = 0; i < 10; ++i) {
      s = s * 1103515245u + 12345u;
      x.values.push_back(static_cast<double>((s >> 8) % 1000) / 10.0 + j);
    }
    g.push_back(std::move(x));
  }
  const auto t0 = std::chrono::steady_clock::now();
  const LinconResult r = lincon(g);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.comparisons.size(), 4950u);
  EXPECT_DOUBLE_EQ(r.comparisons[4949].crit, smm_quantile(0.95, 4950, r.comparisons[4949].df));
  EXPECT_LT(sec, 10.0);
  std::printf("lincon, 100 groups: %.2f s\n", sec);
}

}  // namespace
}  // namespace efference::stats
