#pragma once
// Adam as tf.keras.optimizers.Adam (Keras 2.x, TF 2) computes it, which is what the authors
// trained with. Keras folds both bias corrections into the step size and adds epsilon to the
// UNcorrected sqrt(v) ("epsilon hat" of Kingma & Ba, sec. 2, last paragraph):
//
//   t      <- t + 1
//   m      <- b1 m + (1 - b1) g
//   v      <- b2 v + (1 - b2) g^2
//   lr_t    = lr sqrt(1 - b2^t) / (1 - b1^t)
//   theta  <- theta - lr_t m / (sqrt(v) + eps)
//
// PyTorch instead divides by sqrt(v / (1 - b2^t)) + eps; the two differ while sqrt(v) is
// comparable to eps (first steps, tiny gradients). The optimizer owns m and v over the whole
// flat parameter buffer and counts ONE t per step(), so every parameter tensor gets the same
// bias correction (MiniDNN and tiny-dnn counted per block).
#include <cstdint>
#include <span>
#include <vector>

#include "core/huge_pages.hpp"

namespace efference::train {

struct AdamOptions {
  double lr = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-7;  // Keras default (PyTorch: 1e-8)
};

class Adam {
 public:
  // Throws std::invalid_argument naming "Adam" and the argument if one is out of range.
  Adam(std::size_t num_params, const AdamOptions& opts = {});

  // One optimisation step over the whole buffer. params.size() == grads.size() == num_params.
  void step(std::span<float> params, std::span<const float> grads);

  const AdamOptions& options() const { return opts_; }
  std::size_t num_params() const { return m_.size(); }
  std::uint64_t steps() const { return t_; }
  std::span<const float> m() const { return m_; }
  std::span<const float> v() const { return v_; }
  // Restores a checkpointed state (sizes must match num_params).
  void set_state(std::uint64_t t, std::span<const float> m, std::span<const float> v);

 private:
  AdamOptions opts_;
  std::uint64_t t_ = 0;
  HugeVector<float> m_, v_;
};

}  // namespace efference::train
