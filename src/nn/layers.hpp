#pragma once
// The layers of the forward model (Fig. 1), one forward/backward pair each, on S samples of
// one shard or chunk. P is the flat parameter buffer, G its gradient (accumulated into);
// backward passes take the gradient at the block's output and use the shard's scratch.
#include <array>
#include <cstdint>

#include "nn/passes.hpp"
#include "nn/workspace.hpp"

namespace efference::nn {

// Dropout keys of one encoder pass, (kDropLayers, S): from (seed, sample index in the batch,
// pass, layer), so a sample's masks do not depend on the shard it lands in.
void dropout_keys(std::uint64_t seed, int first, int S, int pass, std::uint64_t* keys);

// x0 (S, 1 plane full) padded image -> F[:, 0:kFeature] visual features (ld kFused).
// keys (kDropLayers, S) or null for dropout off. conv1, if given with keys: the first
// convolution's output on these samples before dropout (a dropout-off pass's e.a1), which no
// mask changes, so it is not computed again.
template <class T>
void visual_forward(const ParamLayout& L, const T* P, const T* x0, int S, const std::uint64_t* keys,
                    double dropout, EncActs<T>& e, const T* conv1 = nullptr);
// dF (S, kFused), its visual part already through the feature ReLU -> G of the visual layers.
template <class T>
void visual_backward(const ParamLayout& L, const T* P, T* G, const T* x0, int S, EncActs<T>& e,
                     const T* dF, T drop_scale, ShardWork<T>& w);

// x (S, kJoints) joints (branch 0) or commands (1) -> F[:, (1 + branch) kFeature ...].
template <class T>
void vector_forward(const ParamLayout& L, const T* P, int branch, const T* x, int S,
                    const std::uint64_t* keys, double dropout, EncActs<T>& e);
template <class T>
void vector_backward(const ParamLayout& L, const T* P, T* G, int branch, const T* x, int S,
                     EncActs<T>& e, T* dF, T drop_scale, ShardWork<T>& w);

// The three encoders: x0, joints, commands -> e.F (S, kFused).
template <class T>
void encoder_forward(const ParamLayout& L, const T* P, const T* x0, const T* joints,
                     const T* commands, int S, const std::uint64_t* keys, double dropout,
                     EncActs<T>& e, const T* conv1 = nullptr);
// dF (S, kFused) (overwritten) -> G of the encoders.
template <class T>
void encoder_backward(const ParamLayout& L, const T* P, T* G, const T* x0, const T* joints,
                      const T* commands, int S, EncActs<T>& e, T* dF, T drop_scale,
                      ShardWork<T>& w);

// F (S, kFused) -> g.w (S, kModalities) = softmax(sigmoid(dense3(dense16(F))))
template <class T>
void gate_forward(const ParamLayout& L, const T* P, const T* F, int S, GateActs<T>& g);
// dw (S, kModalities) -> dF += ..., G of the gate
template <class T>
void gate_backward(const ParamLayout& L, const T* P, T* G, const T* F, const GateActs<T>& g,
                   const T* dw, int S, T* dF, ShardWork<T>& w);

// F (S, kFused), w (S, kModalities) -> z (S, kFeature) = sum_k w_k F_k
template <class T>
void fuse_forward(const T* F, const T* wts, int S, T* z);
// dZ (S, kFeature) -> dF += w dZ, dw (S, kModalities) = <dZ, F_k> (dw may be null)
template <class T>
void fuse_backward(const T* F, const T* wts, const T* dZ, int S, T* dF, T* dw);

// d.z (S, kFeature) -> d.o (S, 1 plane full). The last activation is `out` (the training
// step passes the options'; evaluation and prediction relu).
template <class T>
void decoder_forward(const ParamLayout::Decoder& D, const T* P, int S, OutputActivation out,
                     T slope, DecActs<T>& d);
// Gradient of sum_s c_s * SE_s through the decoder -> dZ (S, kFeature) (overwritten).
template <class T>
void decoder_backward(const ParamLayout::Decoder& D, const T* P, T* G, int S, const DecActs<T>& d,
                      const T* flow, const T* c, OutputActivation out, T slope, T* dZ,
                      ShardWork<T>& w);

// o (S, 1 plane full) against flow (S, kImage, kImage) -> se (S) sums of squared errors.
template <class T>
void squared_error(const T* o, const T* flow, int S, T* se);
// Of sample s: output pixels above zero; above thr in the output, the target, both.
template <class T>
int pixels_above_zero(const T* o, int s);
template <class T>
std::array<int, 3> pixels_masked(const T* o, const T* flow, int s, T thr);
// Of sample s, by its source map (0 static, 1 arm, 2 ball): the squared error summed over the
// arm's and over the balls' pixels (in double: these sums are over few pixels, reported
// alone), the pixel counts, and the arm pixels above thr in the output.
struct SourceTerms {
  double self_se = 0, other_se = 0;
  int self_pixels = 0, other_pixels = 0, self_masked = 0;
};
template <class T>
SourceTerms source_terms(const T* o, const T* flow, const std::uint8_t* source, int s, T thr);

}  // namespace efference::nn
