#include "poisson/cholmod_solver.hpp"

#include <cholmod.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "core/version.hpp"

namespace efference::poisson {
namespace {

// Our index arrays are handed to CHOLMOD without a copy.
static_assert(std::is_same_v<SuiteSparse_long, std::int64_t>,
              "SuiteSparse_long must be int64_t for the zero-copy matrix view");

const char* status_text(int status) {
  switch (status) {
    case CHOLMOD_NOT_INSTALLED:
      return "method not installed";
    case CHOLMOD_OUT_OF_MEMORY:
      return "out of memory";
    case CHOLMOD_TOO_LARGE:
      return "problem too large";
    case CHOLMOD_INVALID:
      return "invalid input";
    case CHOLMOD_GPU_PROBLEM:
      return "GPU problem";
    case CHOLMOD_NOT_POSDEF:
      return "matrix not positive definite";
    case CHOLMOD_DSMALL:
      return "diagonal of the factor tiny";
    default:
      return "unknown status";
  }
}

}  // namespace

struct CholmodSolver::Impl {
  cholmod_common common;
  cholmod_factor* factor = nullptr;
  SparseSymmetric pattern;  // values unused: the pattern the factor was analysed for
  std::int64_t factored_n = -1;
  SolverCounts counts;

  Impl() {
    if (!cholmod_l_start(&common)) throw std::runtime_error("cholmod_l_start failed");
    common.print = 0;  // errors become exceptions below, not lines on stderr
    common.supernodal = CHOLMOD_SIMPLICIAL;
    common.nmethods = 1;
    common.method[0].ordering = CHOLMOD_AMD;
    common.postorder = 1;
    // LL' rather than LDL': LDL' also factorizes indefinite matrices, LL' fails on a
    // non-positive pivot, which is how a system that should be positive definite is caught.
    common.final_ll = 1;
  }
  ~Impl() {
    if (factor) cholmod_l_free_factor(&factor, &common);
    cholmod_l_finish(&common);
  }

  void check(const char* what) const {
    if (common.status != CHOLMOD_OK)
      throw std::runtime_error(std::string("CHOLMOD ") + what + ": " + status_text(common.status) +
                               " (status " + std::to_string(common.status) + ")");
  }

  // A read-only CHOLMOD view of a (CHOLMOD does not write an input matrix).
  static cholmod_sparse view(const SparseSymmetric& a) {
    cholmod_sparse s;
    std::memset(&s, 0, sizeof s);
    s.nrow = s.ncol = static_cast<std::size_t>(a.n);
    s.nzmax = static_cast<std::size_t>(a.stored());
    s.p = const_cast<std::int64_t*>(a.col_start.data());
    s.i = const_cast<std::int64_t*>(a.row.data());
    s.x = const_cast<double*>(a.value.data());
    s.stype = 1;  // upper triangle stored
    s.itype = CHOLMOD_LONG;
    s.xtype = CHOLMOD_REAL;
    s.dtype = CHOLMOD_DOUBLE;
    s.sorted = 1;
    s.packed = 1;
    return s;
  }
};

CholmodSolver::CholmodSolver() : impl_(std::make_unique<Impl>()) {
  register_library_version("cholmod", cholmod_version());
}
CholmodSolver::~CholmodSolver() = default;
CholmodSolver::CholmodSolver(CholmodSolver&&) noexcept = default;
CholmodSolver& CholmodSolver::operator=(CholmodSolver&&) noexcept = default;

void CholmodSolver::factorize(const SparseSymmetric& a) {
  Impl& m = *impl_;
  if (a.n <= 0) throw std::invalid_argument("CholmodSolver::factorize: empty matrix");
  cholmod_sparse s = Impl::view(a);
  m.factored_n = -1;
  if (!m.factor || !m.pattern.same_pattern(a)) {
    if (m.factor) cholmod_l_free_factor(&m.factor, &m.common);
    m.factor = cholmod_l_analyze(&s, &m.common);
    m.check("analyze");
    m.pattern.n = a.n;
    m.pattern.col_start = a.col_start;
    m.pattern.row = a.row;
    ++m.counts.analyses;
  }
  cholmod_l_factorize(&s, m.factor, &m.common);
  // A matrix that is not positive definite is only a warning to CHOLMOD; here it is an
  // error, since every system we build is positive definite by construction.
  m.check("factorize");
  if (m.factor->minor < m.factor->n)
    throw std::runtime_error("CHOLMOD factorize: matrix not positive definite at column " +
                             std::to_string(m.factor->minor));
  ++m.counts.factorizations;
  m.counts.factor_entries = static_cast<std::int64_t>(m.common.lnz);
  m.factored_n = a.n;
}

std::vector<double> CholmodSolver::solve(const std::vector<double>& b) {
  Impl& m = *impl_;
  if (m.factored_n < 0) throw std::logic_error("CholmodSolver::solve before factorize");
  if (static_cast<std::int64_t>(b.size()) != m.factored_n)
    throw std::invalid_argument("CholmodSolver::solve: right-hand side of size " +
                                std::to_string(b.size()) + " for a system of " +
                                std::to_string(m.factored_n));
  cholmod_dense rhs;
  std::memset(&rhs, 0, sizeof rhs);
  rhs.nrow = rhs.nzmax = rhs.d = b.size();
  rhs.ncol = 1;
  rhs.x = const_cast<double*>(b.data());
  rhs.xtype = CHOLMOD_REAL;
  rhs.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* x = cholmod_l_solve(CHOLMOD_A, m.factor, &rhs, &m.common);
  m.check("solve");
  const auto* xs = static_cast<const double*>(x->x);
  std::vector<double> out(xs, xs + b.size());
  cholmod_l_free_dense(&x, &m.common);
  ++m.counts.solves;
  return out;
}

const SolverCounts& CholmodSolver::counts() const { return impl_->counts; }

std::string cholmod_version() {
  int v[3] = {0, 0, 0};
  cholmod_l_version(v);
  return std::to_string(v[0]) + "." + std::to_string(v[1]) + "." + std::to_string(v[2]);
}

}  // namespace efference::poisson
