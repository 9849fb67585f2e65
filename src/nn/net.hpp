#pragma once
// The engine behind Model, templated on the scalar so the same training step runs in float
// (training) and double (gradient checks of the whole model, tests/nn).
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "nn/model.hpp"

namespace efference::nn {

// Offsets of the parameter tensors in the flat buffer. Conv kernels (cout, cin, 3, 3) as
// PyTorch; dense kernels (in, out) as Keras; the visual dense reads the 4x4x32 map in Keras'
// NHWC flatten order, so weights map 1:1 onto both frameworks.
struct ParamLayout {
  struct Conv {
    std::size_t w = 0, b = 0;
    int cin = 0, cout = 0;
  };
  struct Dense {
    std::size_t w = 0, b = 0;
    int in = 0, out = 0;
  };
  struct Decoder {
    Dense fc;
    Conv c1, c2;
  };
  Conv vconv[5];
  Dense vfc;
  Dense vec[2][4];  // [proprio, motor][layer]
  Dense g1, g2;
  Decoder dec[4];  // main, aux visual, aux proprio, aux motor (aliases of main when Shared)
  std::vector<Model::Tensor> tensors;
  std::size_t total = 0;
  explicit ParamLayout(AuxDecoder aux);
};

template <class T>
struct BatchT {
  int size = 0;
  const T* image = nullptr;     // (B, 32, 32)
  const T* joints = nullptr;    // (B, 16)
  const T* commands = nullptr;  // (B, 16)
  const T* flow = nullptr;      // (B, 32, 32)
};

// Fixed shard count of the data-parallel training step (independent of the thread count).
inline constexpr int kShards = 4;
// Samples per work item in evaluate() and predict().
inline constexpr int kChunk = 8;

template <class T>
struct ShardWork;

template <class T>
class Engine {
 public:
  Engine(const ModelOptions& opts, const ParamLayout& layout);
  ~Engine();
  Engine(Engine&&) noexcept;
  Engine& operator=(Engine&&) noexcept;

  // grads: layout.total scalars, overwritten.
  LossTerms train_step(const T* params, const BatchT<T>& batch, std::uint64_t dropout_seed,
                       T* grads);
  LossTerms evaluate(const T* params, const BatchT<T>& batch);
  void predict(const T* params, const BatchT<T>& batch, T* flow_out, T* miw_out,
               const std::array<T, 3>* weights);
  // Gradient-check hook: while on, the quantities the step treats as constants (aux-term
  // weights without aux_weight_gradient, the Paper target's L_aux, the custom pass's
  // regularised w) keep the values of the last step run with the hook off, so central
  // differences see the same function the analytic gradient differentiates.
  void freeze_detached(bool on);
  // Bytes held by the workspaces (for the memory report).
  std::size_t workspace_bytes() const;

 private:
  struct State;
  std::unique_ptr<State> st_;
};

extern template class Engine<float>;
extern template class Engine<double>;

// Per-sample FLOPs (2 x multiply-accumulates, as torch_reference.py analytic_macs).
double train_flops(const ModelOptions& opts);
double predict_flops();

}  // namespace efference::nn
