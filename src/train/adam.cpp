#include "train/adam.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace efference::train {

namespace {
void require(bool ok, const char* arg, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("Adam: ") + arg + " " + what);
}
}  // namespace

Adam::Adam(std::size_t num_params, const AdamOptions& opts) : opts_(opts) {
  require(num_params > 0, "num_params", "must be positive");
  require(std::isfinite(opts.lr) && opts.lr > 0, "lr", "must be finite and > 0");
  require(opts.beta1 >= 0 && opts.beta1 < 1, "beta1", "must be in [0, 1)");
  require(opts.beta2 >= 0 && opts.beta2 < 1, "beta2", "must be in [0, 1)");
  require(std::isfinite(opts.eps) && opts.eps > 0, "eps", "must be finite and > 0");
  m_.assign(num_params, 0.0f);
  v_.assign(num_params, 0.0f);
}

void Adam::step(std::span<float> params, std::span<const float> grads) {
  require(params.size() == m_.size(), "params", "size differs from num_params");
  require(grads.size() == m_.size(), "grads", "size differs from num_params");
  ++t_;
  const double td = static_cast<double>(t_);
  // The step size is computed once per step in double; the element loop is float like TF's
  // ResourceApplyAdam kernel. Each element is independent, so the thread split cannot
  // change any bit.
  const auto lr_t = static_cast<float>(opts_.lr * std::sqrt(1.0 - std::pow(opts_.beta2, td)) /
                                       (1.0 - std::pow(opts_.beta1, td)));
  const auto b1 = static_cast<float>(opts_.beta1), b2 = static_cast<float>(opts_.beta2);
  const auto c1 = static_cast<float>(1.0 - opts_.beta1), c2 = static_cast<float>(1.0 - opts_.beta2);
  const auto eps = static_cast<float>(opts_.eps);
  float* p = params.data();
  const float* g = grads.data();
  float* m = m_.data();
  float* v = v_.data();
  // Fixed blocks, so the vector body / scalar tail split of every element is the same
  // whatever the thread count (a contracted FMA in one path only would otherwise show).
  constexpr std::int64_t kBlock = 4096;
  const auto n = static_cast<std::int64_t>(m_.size());
  const std::int64_t blocks = (n + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static) if (blocks > 16)
  for (std::int64_t b = 0; b < blocks; ++b) {
    const std::int64_t end = std::min(n, (b + 1) * kBlock);
    for (std::int64_t i = b * kBlock; i < end; ++i) {
      m[i] = b1 * m[i] + c1 * g[i];
      v[i] = b2 * v[i] + c2 * (g[i] * g[i]);
      p[i] -= lr_t * m[i] / (std::sqrt(v[i]) + eps);
    }
  }
}

void Adam::set_state(std::uint64_t t, std::span<const float> m, std::span<const float> v) {
  require(m.size() == m_.size(), "m", "size differs from num_params");
  require(v.size() == v_.size(), "v", "size differs from num_params");
  t_ = t;
  m_.assign(m.begin(), m.end());
  v_.assign(v.begin(), v.end());
}

}  // namespace efference::train
