#pragma once
// Model's passes (training step, evaluate, predict), templated on the scalar so the same training
// step runs in float (training) and double (gradient checks of the whole model, tests/nn).
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "nn/model.hpp"

namespace efference::nn {

// The shapes of Fig. 1.
using robot::kPixels;
inline constexpr int kModalities = 3;                  // visual, proprio, motor
inline constexpr int kFused = kModalities * kFeature;  // [visual | proprio | motor] features
inline constexpr int kVisualConvs = 5;
inline constexpr int kVisualChannels[kVisualConvs + 1] = {1, 8, 8, 16, 16, 32};
inline constexpr int kVisualMap = kImage / 8;  // side of the last pooled map (three pools)
inline constexpr int kVisualFlat = kVisualMap * kVisualMap * kVisualChannels[kVisualConvs];
inline constexpr int kVectorLayers = 4;  // dense layers of the proprio and motor branches
inline constexpr int kVectorWidths[kVectorLayers + 1] = {kJoints, 2 * kJoints, 4 * kJoints,
                                                         8 * kJoints, kFeature};
inline constexpr int kGateHidden = 16;
inline constexpr int kDecoderSide = kImage / 2;  // the decoder's dense output as one plane
inline constexpr int kDecoderHidden = kDecoderSide * kDecoderSide;
inline constexpr int kDecoderChannels = 8;
inline constexpr int kDecoders = 4;  // main, aux visual, aux proprio, aux motor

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
  Conv vconv[kVisualConvs];
  Dense vfc;
  Dense vec[2][kVectorLayers];  // [proprio, motor][layer]
  Dense g1, g2;
  Decoder dec[kDecoders];  // aux heads alias the main decoder when Shared
  std::vector<Model::Tensor> tensors;
  std::size_t total = 0;
  explicit ParamLayout(AuxDecoder aux);
};

template <class T>
struct BatchT {
  int size = 0;
  const T* image = nullptr;              // (B, kImage, kImage)
  const T* joints = nullptr;             // (B, kJoints)
  const T* commands = nullptr;           // (B, kJoints)
  const T* flow = nullptr;               // (B, kImage, kImage)
  const std::uint8_t* source = nullptr;  // (B, kImage, kImage) or null (evaluate only)
};

// Fixed shard count of the data-parallel training step (independent of the thread count).
inline constexpr int kShards = 4;
// Samples per work item in evaluate() and predict().
inline constexpr int kChunk = 8;

template <class T>
class Passes {
 public:
  Passes(const ModelOptions& opts, const ParamLayout& layout);
  ~Passes();
  Passes(Passes&&) noexcept;
  Passes& operator=(Passes&&) noexcept;

  // grads: layout.total scalars, overwritten.
  LossTerms train_step(const T* params, const BatchT<T>& batch, std::uint64_t dropout_seed,
                       T* grads);
  // mask_threshold binarises the output and the target for main_masked and the IoUs.
  LossTerms evaluate(const T* params, const BatchT<T>& batch, float mask_threshold);
  // One prediction per weighting (Model::predict_each) into flow_out[c] (null: none).
  void predict(const T* params, const BatchT<T>& batch, std::span<const Weighting> weights,
               std::span<T* const> flow_out, T* miw_out);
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

extern template class Passes<float>;
extern template class Passes<double>;

// Per-sample FLOPs (2 x multiply-accumulates, as bench/torch_peer.py counts them).
double train_flops(const ModelOptions& opts);
double predict_flops();

}  // namespace efference::nn
