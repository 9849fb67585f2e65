#include "poisson/sparse_matrix.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace efference::poisson {

void SymmetricBuilder::reserve(std::size_t entries) {
  row_.reserve(entries);
  col_.reserve(entries);
  val_.reserve(entries);
}

void SymmetricBuilder::add(std::int64_t i, std::int64_t j, double v) {
  if (i < 0 || j < 0 || i >= n_ || j >= n_)
    throw std::out_of_range("SymmetricBuilder: entry (" + std::to_string(i) + ", " +
                            std::to_string(j) + ") outside a " + std::to_string(n_) +
                            "-square matrix");
  row_.push_back(std::min(i, j));
  col_.push_back(std::max(i, j));
  val_.push_back(v);
}

SparseSymmetric SymmetricBuilder::build() const {
  SparseSymmetric a;
  a.n = n_;
  const std::size_t m = row_.size();
  // Counting sort by column keeps the insertion order within a column (stable), which
  // fixes the order duplicates are summed in.
  std::vector<std::int64_t> start(static_cast<std::size_t>(n_) + 1, 0);
  for (std::size_t k = 0; k < m; ++k) ++start[static_cast<std::size_t>(col_[k]) + 1];
  for (std::int64_t c = 0; c < n_; ++c) start[c + 1] += start[c];
  std::vector<std::int64_t> order(m), next(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < m; ++k) order[next[col_[k]]++] = static_cast<std::int64_t>(k);

  a.col_start.assign(static_cast<std::size_t>(n_) + 1, 0);
  a.row.reserve(m);
  a.value.reserve(m);
  std::vector<std::int64_t> column;
  for (std::int64_t c = 0; c < n_; ++c) {
    column.assign(order.begin() + start[c], order.begin() + start[c + 1]);
    std::stable_sort(column.begin(), column.end(),
                     [this](std::int64_t x, std::int64_t y) { return row_[x] < row_[y]; });
    for (std::size_t k = 0; k < column.size(); ++k) {
      const std::int64_t e = column[k];
      if (k > 0 && row_[e] == a.row.back())
        a.value.back() += val_[e];
      else {
        a.row.push_back(row_[e]);
        a.value.push_back(val_[e]);
      }
    }
    a.col_start[c + 1] = static_cast<std::int64_t>(a.row.size());
  }
  return a;
}

void multiply(const SparseSymmetric& a, const double* x, double* y) {
  std::fill(y, y + a.n, 0.0);
  for (std::int64_t c = 0; c < a.n; ++c)
    for (std::int64_t k = a.col_start[c]; k < a.col_start[c + 1]; ++k) {
      const std::int64_t r = a.row[k];
      y[r] += a.value[k] * x[c];
      if (r != c) y[c] += a.value[k] * x[r];
    }
}

double relative_residual(const SparseSymmetric& a, const std::vector<double>& x,
                         const std::vector<double>& b) {
  assert(static_cast<std::int64_t>(x.size()) == a.n && static_cast<std::int64_t>(b.size()) == a.n);
  std::vector<double> ax(static_cast<std::size_t>(a.n));
  multiply(a, x.data(), ax.data());
  double rr = 0, bb = 0;
  for (std::int64_t i = 0; i < a.n; ++i) {
    const double d = ax[i] - b[i];
    rr += d * d;
    bb += b[i] * b[i];
  }
  return bb > 0 ? std::sqrt(rr / bb) : std::sqrt(rr);
}

}  // namespace efference::poisson
