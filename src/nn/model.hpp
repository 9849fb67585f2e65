#pragma once
// The gated multi-modal forward model of the paper (Fig. 1, eqs. 1-2) with hand-written
// forward and backward passes. Parameters live in one flat float buffer with views into it;
// gradients mirror it, so Adam, reduction and checkpoints are one loop each.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "robot/robot.hpp"

namespace efference::nn {

using robot::kImage;
using robot::kJoints;
inline constexpr int kFeature = 256;  // width of each modality's features
// The reference's binarisation of a flow magnitude: attenuation masks pixels above it.
inline constexpr float kReferenceMaskThreshold = 0.001f;

// Variants (docs/model.md has the full account; tests/nn checks each):
//  aux_decoder   Shared: the aux heads reuse the main decoder's layers (paper);
//                Separate: each aux head has its own decoder (authors' code; 504,255 params).
//  regulariser   Paper: eq. (2) per sample in training, w' = w - beta (w - sigmoid(exp(-L^2)))
//                with L the sample's per-pixel-mean aux loss of that modality, taken as a
//                constant (stop-gradient on the target), so dw'/dw = 1 - beta;
//                AsCoded: w' = w - mean_batch(beta (w - sigmoid(exp(-w^2)))^2), target with
//                gradient (couples the samples of a batch); None: w' = w.
//                Evaluation and prediction never regularise.
//  aux_weight_gradient  whether the w in alpha * sum_k w_k SE_aux_k receives gradient. That w
//                is the gate output before the regulariser.
//  custom_fusion_pass  the authors' train_step: w from a dropout-off encoder pass, the Keras
//                call (pass A with dropout -> gate -> regulariser -> main decoder; pass B with
//                new masks -> aux heads) and se(main_decoder(fuse(f0, regul(w)))) with
//                constant w. Dropout masks: (seed, sample index, pass 1 = A / 2 = B, layer).
//  paper():    Shared, Paper, aux_weight_gradient, no custom pass (one dropout pass).
//  as_coded(): Separate, AsCoded, no aux weight gradient, custom pass (= the faithful step
//              of bench/torch_peer.py).
enum class AuxDecoder { Shared, Separate };
enum class Regulariser { Paper, AsCoded, None };
// The decoders' last activation in training. Relu is the paper's and the code's: it dies in
// the first steps of most runs (docs/model.md, "Learning on DS1"). Leaky keeps a
// gradient of output_slope below zero in training; evaluation, prediction and attenuation
// always see relu's output, max(0, conv), so a static pixel predicted below zero is 0.
enum class OutputActivation { Relu, Leaky };

struct ModelOptions {
  AuxDecoder aux_decoder = AuxDecoder::Shared;
  Regulariser regulariser = Regulariser::Paper;
  bool aux_weight_gradient = true;  // w in the alpha-weighted aux term receives gradient
  bool custom_fusion_pass = false;  // the authors' extra pass (as-coded)
  OutputActivation output = OutputActivation::Relu;
  double output_slope = 0.01;  // Leaky: the slope below zero, in training only
  // Gain on the Glorot limit of the decoders' last kernel at initialisation. 1 is Keras'.
  // Smaller starts the output near 0, the scale of the targets (docs/model.md).
  double output_init = 1.0;
  double alpha = 0.5;
  double beta = 0.05;
  double dropout = 0.4;
  static ModelOptions paper();
  static ModelOptions as_coded();
  // The presets by the names job files and bench commands use (kVariants); throws
  // InputError naming the name otherwise.
  static ModelOptions variant(const std::string& name);
};
inline constexpr const char* kVariants[] = {"paper", "as-coded"};

// One batch, row-major, already scaled: images / 255, joints and commands in [0, 1].
struct Batch {
  int size = 0;
  const float* image = nullptr;     // (B, 32, 32)
  const float* joints = nullptr;    // (B, 16)
  const float* commands = nullptr;  // (B, 16)
  const float* flow = nullptr;      // (B, 32, 32) target; may be null for prediction
  // (B, 32, 32) /samples/source (0 static, 1 arm, 2 ball), or null; read by evaluate only.
  const std::uint8_t* source = nullptr;
};

// Sums over the batch and pixels (the authors' gradients are of the sum), and the loss of
// eq. (1) as optimised.
struct LossTerms {
  double main_se = 0;               // sum of squared errors, main output
  std::array<double, 3> aux_se{};   // visual, proprio, motor
  double total = 0;                 // value whose gradient is returned
  std::array<double, 3> miw_sum{};  // sum over the batch of the fusion weights (v, p, m)
  int count = 0;                    // samples
  // SE of the custom-fusion term (as-coded only; included in `total`). miw_sum
  // holds the weights of the aux term: the dropout-off gate's with custom_fusion_pass, the
  // training pass's gate output otherwise (evaluate: the dropout-off gate's).
  double custom_se = 0;
  // evaluate only: main-output pixels above zero, summed over the batch. A run whose final
  // ReLU has died (docs/model.md, "Learning on DS1") has none.
  std::int64_t main_active = 0;
  // evaluate only: pixels above the mask threshold in the main output, in the target, in both.
  std::int64_t main_masked = 0, flow_masked = 0, both_masked = 0;
  // evaluate with a source only: the main output's squared error summed over the arm's
  // moving pixels (source 1) and over the balls' (source 2), those pixels' counts, and the
  // arm pixels whose output is above the mask threshold.
  double self_se = 0, other_se = 0;
  std::int64_t self_pixels = 0, other_pixels = 0, self_masked = 0;
};

// The fusion weights of one prediction of a batch: the learned MIW (sets null), one set for
// every sample (sets[0]), or with per_sample one set per sample (sets[s] for sample s:
// weights that vary over a test sequence).
struct Weighting {
  const std::array<float, 3>* sets = nullptr;
  bool per_sample = false;
};

class Model {
 public:
  Model(const ModelOptions& opts, std::uint64_t init_seed);  // Glorot-uniform, zero biases
  ~Model();
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;

  const ModelOptions& options() const;
  std::size_t num_params() const;
  std::span<float> params();
  std::span<const float> params() const;
  // Names and offsets of the parameter tensors (for checkpoints and gradient checks).
  struct Tensor {
    std::string name;
    std::size_t offset, size;
  };
  const std::vector<Tensor>& tensors() const;

  // Training forward + backward on one batch with dropout on. Writes d(total)/d(params)
  // into `grads` (num_params floats, overwritten). The batch is split into fixed shards
  // whose gradients are reduced in a fixed order, so results are bitwise identical for any
  // OpenMP thread count. Dropout masks derive from (dropout_seed, sample index in batch).
  LossTerms train_step(const Batch& batch, std::uint64_t dropout_seed, std::span<float> grads);

  // Evaluation: dropout off. Loss terms as the validation loss uses them.
  LossTerms evaluate(const Batch& batch, float mask_threshold);

  // Prediction, dropout off. `flow_out` (B,32,32); `miw_out` (B,3) learned weights or null.
  // With `weights` given, the decoder runs on sum_k weights[k] * feature_k instead of the
  // learned MIW (WS0..WS5 and time-varying weights), no renormalisation.
  void predict(const Batch& batch, float* flow_out, float* miw_out,
               const std::array<float, 3>* weights = nullptr);
  // predict() under several weightings at once into flow_out[c] (null: not wanted). The
  // encoders and the gate run once for all of them; each output is bit for bit predict()'s
  // with that weighting, and a per-sample weighting's sample s is predict()'s of that sample
  // with sets[s] (a sample's prediction does not depend on the others in its batch).
  void predict_each(const Batch& batch, std::span<const Weighting> weights,
                    std::span<float* const> flow_out, float* miw_out = nullptr);

  // FLOPs of one training sample's forward+backward (for the benchmark).
  double train_flops_per_sample() const;
  double predict_flops_per_sample() const;
  // Bytes held by the training/prediction workspaces (allocated on first use).
  std::size_t workspace_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace efference::nn
