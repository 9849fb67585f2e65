#pragma once
// Symmetric sparse matrices as CHOLMOD reads them: the upper triangle in compressed
// columns, rows sorted within a column, duplicates summed. Kept independent of CHOLMOD so
// the systems can be checked (residuals) without the solver that produced the answer.
#include <cstdint>
#include <vector>

namespace efference::poisson {

struct SparseSymmetric {
  std::int64_t n = 0;
  std::vector<std::int64_t> col_start;  // n + 1 entries
  std::vector<std::int64_t> row;        // row index of each stored entry (row <= column)
  std::vector<double> value;

  std::int64_t stored() const { return static_cast<std::int64_t>(row.size()); }
  // Same n and the same stored positions: a factorization's analysis can be reused.
  bool same_pattern(const SparseSymmetric& o) const {
    return n == o.n && col_start == o.col_start && row == o.row;
  }
};

// Collects entries in any order; entries at the same position are summed in the order they
// were added, so the values (and so every result computed from them) do not depend on
// anything but the calls. Explicit zeros are kept: the pattern depends only on which
// positions were added, so systems built the same way share one analysis.
class SymmetricBuilder {
 public:
  explicit SymmetricBuilder(std::int64_t n) : n_(n) {}
  void reserve(std::size_t entries);
  // Adds v at (i, j) of the symmetric matrix; (i, j) and (j, i) are the same entry, so an
  // off-diagonal coupling is added once.
  void add(std::int64_t i, std::int64_t j, double v);
  SparseSymmetric build() const;

 private:
  std::int64_t n_;
  std::vector<std::int64_t> row_, col_;
  std::vector<double> val_;
};

// y = A x for the full symmetric matrix of a (both triangles).
void multiply(const SparseSymmetric& a, const double* x, double* y);

// ||A x - b||_2 / ||b||_2 (||A x||_2 when b is zero).
double relative_residual(const SparseSymmetric& a, const std::vector<double>& x,
                         const std::vector<double>& b);

}  // namespace efference::poisson
