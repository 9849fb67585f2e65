#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "poisson/cholmod_solver.hpp"
#include "poisson/sparse_matrix.hpp"

namespace efference::poisson {
namespace {

// The n x n matrix of a path graph's Laplacian plus shift * I (positive definite for
// shift > 0), built with its entries in a scrambled order and the couplings given from
// both sides of the diagonal.
SparseSymmetric path_laplacian(int n, double shift) {
  SymmetricBuilder b(n);
  for (int i = n - 1; i >= 0; --i) {
    if (i + 1 < n) b.add(i + 1, i, -1.0);  // lower triangle: stored as (i, i + 1)
    b.add(i, i, shift);
    b.add(i, i, (i > 0) + (i + 1 < n));
  }
  return b.build();
}

std::vector<double> dense(const SparseSymmetric& a) {
  std::vector<double> d(static_cast<std::size_t>(a.n * a.n), 0.0);
  for (std::int64_t c = 0; c < a.n; ++c)
    for (std::int64_t k = a.col_start[c]; k < a.col_start[c + 1]; ++k) {
      d[a.row[k] * a.n + c] += a.value[k];
      if (a.row[k] != c) d[c * a.n + a.row[k]] += a.value[k];
    }
  return d;
}

TEST(SymmetricBuilder, UpperTriangleSortedDuplicatesSummedZerosKept) {
  SymmetricBuilder b(3);
  b.add(2, 0, 1.5);
  b.add(1, 1, 0.0);
  b.add(0, 0, 2.0);
  b.add(0, 2, 0.5);
  b.add(0, 0, 1.0);
  const SparseSymmetric a = b.build();
  EXPECT_EQ(a.col_start, (std::vector<std::int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(a.row, (std::vector<std::int64_t>{0, 1, 0}));
  EXPECT_EQ(a.value, (std::vector<double>{3.0, 0.0, 2.0}));
  EXPECT_THROW(b.add(3, 0, 1.0), std::out_of_range);
}

TEST(SymmetricBuilder, MultiplyUsesBothTriangles) {
  const SparseSymmetric a = path_laplacian(5, 0.25);
  const std::vector<double> d = dense(a), x{1, -2, 3, 0.5, -1};
  std::vector<double> y(5);
  multiply(a, x.data(), y.data());
  for (int r = 0; r < 5; ++r) {
    double want = 0;
    for (int c = 0; c < 5; ++c) want += d[r * 5 + c] * x[c];
    EXPECT_DOUBLE_EQ(y[r], want) << "row " << r;
  }
  EXPECT_EQ(d[0 * 5 + 1], -1.0);
  EXPECT_EQ(d[1 * 5 + 0], -1.0);
  EXPECT_EQ(d[2 * 5 + 2], 2.25);
}

TEST(CholmodSolver, SolvesToRoundingAndReusesTheAnalysis) {
  const int n = 400;
  const SparseSymmetric a = path_laplacian(n, 1e-3);
  std::vector<double> b(n);
  for (int i = 0; i < n; ++i) b[i] = std::sin(0.1 * i) + 0.01 * i;
  CholmodSolver s;
  s.factorize(a);
  const std::vector<double> x = s.solve(b);
  EXPECT_LT(relative_residual(a, x, b), 1e-12);

  // Same pattern, other values: the ordering is kept; other pattern: analysed again.
  const SparseSymmetric a2 = path_laplacian(n, 2.0);
  s.factorize(a2);
  EXPECT_LT(relative_residual(a2, s.solve(b), b), 1e-12);
  EXPECT_EQ(s.counts().analyses, 1);
  const SparseSymmetric a3 = path_laplacian(n / 2, 1.0);
  s.factorize(a3);
  EXPECT_EQ(s.counts().analyses, 2);
  EXPECT_EQ(s.counts().factorizations, 3);
  EXPECT_EQ(s.counts().solves, 2);
  EXPECT_THROW(s.solve(b), std::invalid_argument);  // b has the first system's size

  // A reused analysis gives the bytes of a fresh one.
  s.factorize(a);
  const std::vector<double> again = s.solve(b);
  ASSERT_EQ(again.size(), x.size());
  EXPECT_EQ(std::memcmp(again.data(), x.data(), x.size() * sizeof(double)), 0);
}

TEST(CholmodSolver, RefusesAMatrixThatIsNotPositiveDefinite) {
  CholmodSolver s;
  EXPECT_THROW(s.factorize(path_laplacian(50, -0.5)), std::runtime_error);
  // The singular Laplacian (constants in its null space) is refused too.
  EXPECT_THROW(s.factorize(path_laplacian(50, 0.0)), std::runtime_error);
  EXPECT_THROW(s.solve(std::vector<double>(50, 1.0)), std::logic_error);
  // The solver stays usable after a refusal.
  s.factorize(path_laplacian(50, 1.0));
  const std::vector<double> b(50, 1.0);
  EXPECT_LT(relative_residual(path_laplacian(50, 1.0), s.solve(b), b), 1e-12);
}

TEST(CholmodSolver, ReportsItsVersion) {
  const std::string v = cholmod_version();
  EXPECT_GE(std::count(v.begin(), v.end(), '.'), 2) << v;
  EXPECT_NE(v.rfind("0.", 0), 0u) << v;
}

}  // namespace
}  // namespace efference::poisson
