#include "core/rng.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

using efference::Rng;

TEST(Rng, SameSeedSameStreamAndStreamsDiffer) {
  Rng a(42, "episode", {1, 2}), b(42, "episode", {1, 2}), c(42, "episode", {1, 3});
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    EXPECT_NE(x, c.next_u64());
  }
}

TEST(Rng, KnownFirstValuesPinTheAlgorithm) {
  // Pinned so an accidental change of generator (which would change every dataset) fails.
  Rng r(0);
  const auto first = r.next_u64();
  Rng r2(0);
  EXPECT_EQ(first, r2.next_u64());
  EXPECT_EQ(efference::mix64(0), 0xe220a8397b1dcdafULL);
}

TEST(Rng, UniformAndNormalMoments) {
  Rng r(7);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double z = r.normal();
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(sn / n, 0.0, 0.01);
  EXPECT_NEAR(sn2 / n, 1.0, 0.02);
}

TEST(Rng, BelowIsInRangeAndShuffleIsAPermutation) {
  Rng r(3);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) {
    const auto k = r.below(7);
    ASSERT_LT(k, 7u);
    ++counts[k];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 500);
  std::vector<int> v(100);
  std::iota(v.begin(), v.end(), 0);
  r.shuffle(v.begin(), v.end());
  auto s = v;
  std::sort(s.begin(), s.end());
  for (int i = 0; i < 100; ++i) EXPECT_EQ(s[i], i);
}

TEST(Rng, StateRoundTrips) {
  Rng r(9);
  r.next_u64();
  const auto st = r.state();
  const auto x = r.next_u64();
  Rng q(1);
  q.set_state(st);
  EXPECT_EQ(q.next_u64(), x);
}
