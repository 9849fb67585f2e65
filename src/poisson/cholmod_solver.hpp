#pragma once
// A sparse symmetric positive-definite solver on CHOLMOD. One object owns one
// cholmod_common (cholmod_l_start .. cholmod_l_finish) and the last factorization; use one
// per thread.
//
// Deterministic by construction: a simplicial LDL' factorization (no BLAS, so no threads
// and no BLAS-dependent rounding) under one fixed AMD ordering (no METIS, no choice between
// orderings), so the bytes of a solution depend only on the matrix and the right-hand side.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "poisson/sparse_matrix.hpp"

namespace efference::poisson {

struct SolverCounts {
  std::int64_t analyses = 0;        // orderings + symbolic factorizations
  std::int64_t factorizations = 0;  // numeric factorizations
  std::int64_t solves = 0;
  std::int64_t factor_entries = 0;  // entries of L in the last factorization
};

class CholmodSolver {
 public:
  CholmodSolver();
  ~CholmodSolver();
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;
  CholmodSolver(CholmodSolver&&) noexcept;
  CholmodSolver& operator=(CholmodSolver&&) noexcept;

  // Factorizes a, which must be positive definite (std::runtime_error otherwise). The
  // ordering of the previous call is reused when a has the same pattern.
  void factorize(const SparseSymmetric& a);
  // x = A^-1 b for the last factorized A.
  std::vector<double> solve(const std::vector<double>& b);
  const SolverCounts& counts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "3.0.14": the CHOLMOD the program runs with (recorded in library_versions()).
std::string cholmod_version();

}  // namespace efference::poisson
