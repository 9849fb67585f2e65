#include "nn/layers.hpp"

#include <algorithm>

#include "core/rng.hpp"
#include "nn/kernels.hpp"
#include "nn/simd.hpp"

namespace efference::nn {
namespace {

constexpr int kPitchFull = pitch(kSideFull), kPitchMap = pitch(kSideMap);
// Interior pixel (y, x) of a padded plane of side kImage.
constexpr int interior(int y, int x) { return (y + 1) * kPitchFull + x + 1; }

// The activations' planes: each buffer of EncActs and DecActs holds planes of one side only,
// written in their interior (dropout too), so their zero borders outlast the step.
constexpr Border kept = Border::Kept;

template <class T>
T keep_scale(double dropout) {
  return T(1) / (T(1) - T(dropout));
}

}  // namespace

void dropout_keys(std::uint64_t seed, int first, int S, int pass, std::uint64_t* keys) {
  for (int l = 0; l < kDropLayers; ++l)
    for (int s = 0; s < S; ++s)
      keys[l * S + s] =
          derive_seed(seed, "dropout",
                      {static_cast<std::uint64_t>(first + s), static_cast<std::uint64_t>(pass),
                       static_cast<std::uint64_t>(l)});
}

// x0 (S,1,32) -> conv 8 -> conv 8 -> pool -> conv 16 -> conv 16 -> pool -> conv 32 -> pool
// (S,32,4) -> NHWC flatten (S,512) -> dense (S,256), relu after each, dropout after each of
// the first seven.
template <class T>
void visual_forward(const ParamLayout& L, const T* P, const T* x0, int S, const std::uint64_t* keys,
                    double dropout, EncActs<T>& e, const T* conv1) {
  const std::uint32_t thr = dropout_threshold(dropout);
  const T sc = keep_scale<T>(dropout);
  auto drop = [&](T* x, int C, int n, int layer, const T* src = nullptr) {
    if (keys) dropout_planes(x, S, C, n, keys + layer * S, thr, sc, src);
  };
  const auto* c = L.vconv;
  const int* ch = kVisualChannels;
  if (conv1 && keys) {
    drop(e.a1, ch[1], kSideFull, 0, conv1);
  } else {
    conv3x3_forward(x0, S, ch[0], ch[1], kSideFull, P + c[0].w, P + c[0].b, e.a1, true, kept);
    drop(e.a1, ch[1], kSideFull, 0);
  }
  conv3x3_forward(e.a1, S, ch[1], ch[2], kSideFull, P + c[1].w, P + c[1].b, e.a2, true, kept);
  drop(e.a2, ch[2], kSideFull, 1);
  maxpool2_forward_code(e.a2, S, ch[2], kSideFull, e.p1, e.k1, kept);
  drop(e.p1, ch[2], kSideHalf, 2);
  conv3x3_forward(e.p1, S, ch[2], ch[3], kSideHalf, P + c[2].w, P + c[2].b, e.a3, true, kept);
  drop(e.a3, ch[3], kSideHalf, 3);
  conv3x3_forward(e.a3, S, ch[3], ch[4], kSideHalf, P + c[3].w, P + c[3].b, e.a4, true, kept);
  drop(e.a4, ch[4], kSideHalf, 4);
  maxpool2_forward_code(e.a4, S, ch[4], kSideHalf, e.p2, e.k2, kept);
  drop(e.p2, ch[4], kSideQuarter, 5);
  conv3x3_forward(e.p2, S, ch[4], ch[5], kSideQuarter, P + c[4].w, P + c[4].b, e.a5, true, kept);
  drop(e.a5, ch[5], kSideQuarter, 6);
  maxpool2_forward_code(e.a5, S, ch[5], kSideQuarter, e.p3, e.k3, kept);
  // Keras flattens NHWC: index (y * side + x) * channels + c.
  const int C = ch[kVisualConvs];
  for (int s = 0; s < S; ++s)
    for (int k = 0; k < C; ++k)
      for (int y = 0; y < kSideMap; ++y)
        for (int x = 0; x < kSideMap; ++x)
          e.x5[s * kVisualFlat + (y * kSideMap + x) * C + k] =
              e.p3[(s * C + k) * kPlaneMap + (y + 1) * kPitchMap + x + 1];
  dense_forward(e.x5, kVisualFlat, S, kVisualFlat, kFeature, P + L.vfc.w, P + L.vfc.b, e.F, kFused,
                true);
}

template <class T>
void visual_backward(const ParamLayout& L, const T* P, T* G, const T* x0, int S, EncActs<T>& e,
                     const T* dF, T sc, ShardWork<T>& w) {
  const auto* c = L.vconv;
  const int* ch = kVisualChannels;
  const int C = ch[kVisualConvs];
  const bool fresh = w.defer_wgrad(L.vfc, e.x5, kVisualFlat, dF, kFused, S);
  dense_backward(e.x5, kVisualFlat, dF, kFused, S, kVisualFlat, kFeature, P + L.vfc.w,
                 static_cast<T*>(nullptr), G + L.vfc.b, w.dx5, kVisualFlat, false, fresh,
                 w.transposed(L.vfc.w));
  T* g = w.gB;
  std::fill(g, g + S * C * kPlaneMap, T(0));
  for (int s = 0; s < S; ++s)
    for (int k = 0; k < C; ++k)
      for (int y = 0; y < kSideMap; ++y)
        for (int x = 0; x < kSideMap; ++x)
          g[(s * C + k) * kPlaneMap + (y + 1) * kPitchMap + x + 1] =
              w.dx5[s * kVisualFlat + (y * kSideMap + x) * C + k];
  // A pool's input is a ReLU (and dropout) output: its mask is applied in the pool's backward
  // pass, from the window codes of the forward pass. (Applying the conv inputs' masks in the
  // convolution's stores measured slower: the activations are out of cache and the loads stall the
  // register blocks.)
  maxpool2_code_backward(w.gB, e.k3, S, ch[5], kSideQuarter, w.gA, sc);
  // Each layer's input gradient first, fetching the layer's input x (written in phase 1, out
  // of cache by now) while it computes; the ReLU mask and the weight gradient then read x from
  // cache. The weight gradient depends on neither, so the order keeps every bit. The mask,
  // over whole planes, also zeroes what the input gradient leaves outside its range
  // (Border::Unread).
  const auto layer = [&](int l, int side, const T* x, T* gout, T* gin) {
    const std::size_t count = std::size_t(S) * ch[l] * plane_size(side);
    conv3x3_backward_data(gout, S, ch[l], ch[l + 1], side, P + c[l].w, gin, w.wt, Border::Unread, x,
                          count);
    relu_dropout_backward(gin, x, count, sc);
    conv3x3_backward_weights(gout, x, S, ch[l], ch[l + 1], side, G + c[l].w, G + c[l].b,
                             w.first_write(c[l].w, c[l].b));
  };
  layer(4, kSideQuarter, e.p2, w.gA, w.gB);
  maxpool2_code_backward(w.gB, e.k2, S, ch[4], kSideHalf, w.gA, sc);
  layer(3, kSideHalf, e.a3, w.gA, w.gB);
  layer(2, kSideHalf, e.p1, w.gB, w.gA);
  maxpool2_code_backward(w.gA, e.k1, S, ch[2], kSideFull, w.gB, sc);
  layer(1, kSideFull, e.a1, w.gB, w.gA);
  // The image needs no gradient: only conv1's weights.
  conv3x3_backward_weights(w.gA, x0, S, ch[0], ch[1], kSideFull, G + c[0].w, G + c[0].b,
                           w.first_write(c[0].w, c[0].b));
}

// x (S,16) -> dense 32 -> dense 64 -> dense 128 -> dense 256, relu after each, dropout after
// the first three.
template <class T>
void vector_forward(const ParamLayout& L, const T* P, int branch, const T* x, int S,
                    const std::uint64_t* keys, double dropout, EncActs<T>& e) {
  const std::uint32_t thr = dropout_threshold(dropout);
  const T sc = keep_scale<T>(dropout);
  const auto* d = L.vec[branch];
  const T* in = x;
  int ld = kJoints;
  for (int i = 0; i < kVectorHidden; ++i) {
    dense_forward(in, ld, S, d[i].in, d[i].out, P + d[i].w, P + d[i].b, e.h[branch][i], d[i].out,
                  true);
    if (keys)
      dropout_rows(e.h[branch][i], S, d[i].out, d[i].out,
                   keys + (kVisualDropLayers + kVectorHidden * branch + i) * S, thr, sc);
    in = e.h[branch][i];
    ld = d[i].out;
  }
  const int last = kVectorLayers - 1;
  dense_forward(in, ld, S, d[last].in, d[last].out, P + d[last].w, P + d[last].b,
                e.F + (branch + 1) * kFeature, kFused, true);
}

template <class T>
void vector_backward(const ParamLayout& L, const T* P, T* G, int branch, const T* x, int S,
                     EncActs<T>& e, T* dF, T sc, ShardWork<T>& w) {
  const auto* d = L.vec[branch];
  T* gcur = dF + (branch + 1) * kFeature;
  int ldg = kFused;
  for (int i = kVectorLayers - 1; i >= 0; --i) {
    const T* X = i == 0 ? x : e.h[branch][i - 1];
    const int ldx = i == 0 ? kJoints : d[i].in;
    // The inputs need no gradient: the first layer writes none.
    T* gprev = i == 0 ? nullptr : e.dh[branch][i - 1];
    const bool fresh = w.defer_wgrad(d[i], X, ldx, gcur, ldg, S);
    dense_backward(X, ldx, gcur, ldg, S, d[i].in, d[i].out, P + d[i].w, static_cast<T*>(nullptr),
                   G + d[i].b, gprev, d[i].in, false, fresh, w.transposed(d[i].w));
    if (i > 0) relu_dropout_backward(gprev, e.h[branch][i - 1], S * d[i].in, sc);
    gcur = gprev;
    ldg = i > 0 ? d[i].in : 0;
  }
}

template <class T>
void encoder_forward(const ParamLayout& L, const T* P, const T* x0, const T* joints,
                     const T* commands, int S, const std::uint64_t* keys, double dropout,
                     EncActs<T>& e, const T* conv1) {
  visual_forward(L, P, x0, S, keys, dropout, e, conv1);
  vector_forward(L, P, 0, joints, S, keys, dropout, e);
  vector_forward(L, P, 1, commands, S, keys, dropout, e);
}

template <class T>
void encoder_backward(const ParamLayout& L, const T* P, T* G, const T* x0, const T* joints,
                      const T* commands, int S, EncActs<T>& e, T* dF, T sc, ShardWork<T>& w) {
  if (S <= 0) return;
  // Every feature ends in a relu without dropout.
  relu_dropout_backward(dF, e.F, static_cast<std::size_t>(S) * kFused, T(1));
  visual_backward(L, P, G, x0, S, e, dF, sc, w);
  vector_backward(L, P, G, 0, joints, S, e, dF, sc, w);
  vector_backward(L, P, G, 1, commands, S, e, dF, sc, w);
}

template <class T>
void gate_forward(const ParamLayout& L, const T* P, const T* F, int S, GateActs<T>& g) {
  dense_forward(F, kFused, S, kFused, kGateHidden, P + L.g1.w, P + L.g1.b, g.g1, kGateHidden,
                false);
  dense_forward(g.g1, kGateHidden, S, kGateHidden, kModalities, P + L.g2.w, P + L.g2.b, g.a,
                kModalities, false);
  softmax_sigmoid_forward(g.a, S, g.s, g.w);
}

template <class T>
void gate_backward(const ParamLayout& L, const T* P, T* G, const T* F, const GateActs<T>& g,
                   const T* dw, int S, T* dF, ShardWork<T>& w) {
  softmax_sigmoid_backward(dw, g.s, g.w, S, g.da);
  bool fresh = w.defer_wgrad(L.g2, g.g1, kGateHidden, g.da, kModalities, S);
  dense_backward(g.g1, kGateHidden, g.da, kModalities, S, kGateHidden, kModalities, P + L.g2.w,
                 static_cast<T*>(nullptr), G + L.g2.b, g.dg1, kGateHidden, false, fresh,
                 w.transposed(L.g2.w));
  fresh = w.defer_wgrad(L.g1, F, kFused, g.dg1, kGateHidden, S);
  dense_backward(F, kFused, g.dg1, kGateHidden, S, kFused, kGateHidden, P + L.g1.w,
                 static_cast<T*>(nullptr), G + L.g1.b, dF, kFused, true, fresh,
                 w.transposed(L.g1.w));
}

template <class T>
void fuse_forward(const T* F, const T* wts, int S, T* z) {
  for (int s = 0; s < S; ++s) {
    const T* f = F + s * kFused;
    const T* wk = wts + s * kModalities;
    for (int i = 0; i < kFeature; ++i)
      z[s * kFeature + i] = f[i] * wk[0] + f[kFeature + i] * wk[1] + f[2 * kFeature + i] * wk[2];
  }
}

template <class T>
void fuse_backward(const T* F, const T* wts, const T* dZ, int S, T* dF, T* dw) {
  for (int s = 0; s < S; ++s)
    for (int k = 0; k < kModalities; ++k) {
      T dot = 0;
      const T wk = wts[s * kModalities + k];
      for (int i = 0; i < kFeature; ++i) {
        const T g = dZ[s * kFeature + i];
        dot += g * F[s * kFused + k * kFeature + i];
        dF[s * kFused + k * kFeature + i] += wk * g;
      }
      if (dw) dw[s * kModalities + k] = dot;
    }
}

// z (S,256) -> dense 256 -> plane (S,1,16) -> conv 8 -> upsample (S,8,32) -> conv 1 (S,1,32),
// relu after each but the last, which is `out`.
template <class T>
void decoder_forward(const ParamLayout::Decoder& D, const T* P, int S, OutputActivation out,
                     T slope, DecActs<T>& d) {
  dense_forward(d.z, kFeature, S, kFeature, kDecoderHidden, P + D.fc.w, P + D.fc.b, d.h,
                kDecoderHidden, true);
  pack_planes(d.h, S, kSideHalf, d.hp);
  conv3x3_forward(d.hp, S, 1, kDecoderChannels, kSideHalf, P + D.c1.w, P + D.c1.b, d.d1, true,
                  kept);
  upsample2_forward(d.d1, S, kDecoderChannels, kSideHalf, d.u, kept);
  const bool leaky = out == OutputActivation::Leaky;
  conv3x3_forward(d.u, S, kDecoderChannels, 1, kSideFull, P + D.c2.w, P + D.c2.b, d.o, !leaky,
                  kept);
  if (leaky) leaky_relu_forward(d.o, static_cast<std::size_t>(S) * kPlaneFull, slope);
}

template <class T>
void decoder_backward(const ParamLayout::Decoder& D, const T* P, T* G, int S, const DecActs<T>& d,
                      const T* flow, const T* c, OutputActivation out, T slope, T* dZ,
                      ShardWork<T>& w) {
  if (S <= 0) return;
  T* go = w.gA;
  std::fill(go, go + S * kPlaneFull, T(0));
  for (int s = 0; s < S; ++s) {
    const T k = T(2) * c[s];
    for (int y = 0; y < kImage; ++y)
      for (int x = 0; x < kImage; ++x) {
        const int q = interior(y, x);
        go[s * kPlaneFull + q] = k * (d.o[s * kPlaneFull + q] - flow[s * kPixels + y * kImage + x]);
      }
  }
  if (out == OutputActivation::Leaky)
    leaky_relu_backward(go, d.o, static_cast<std::size_t>(S) * kPlaneFull, slope);
  else
    relu_dropout_backward(go, d.o, S * kPlaneFull, T(1));
  conv3x3_backward_weights(go, d.u, S, kDecoderChannels, 1, kSideFull, G + D.c2.w, G + D.c2.b,
                           w.first_write(D.c2.w, D.c2.b));
  // upsample2_backward here and unpack_planes below read the interior only.
  conv3x3_backward_data(go, S, kDecoderChannels, 1, kSideFull, P + D.c2.w, w.gB, w.wt,
                        Border::Unread);
  upsample2_backward(w.gB, S, kDecoderChannels, kSideHalf, w.gA);
  relu_dropout_backward(w.gA, d.d1, S * kDecoderChannels * kPlaneHalf, T(1));
  conv3x3_backward_weights(w.gA, d.hp, S, 1, kDecoderChannels, kSideHalf, G + D.c1.w, G + D.c1.b,
                           w.first_write(D.c1.w, D.c1.b));
  conv3x3_backward_data(w.gA, S, 1, kDecoderChannels, kSideHalf, P + D.c1.w, w.gB, w.wt,
                        Border::Unread);
  unpack_planes(w.gB, S, kSideHalf, d.dh);
  relu_dropout_backward(d.dh, d.h, S * kDecoderHidden, T(1));
  const bool fresh = w.defer_wgrad(D.fc, d.z, kFeature, d.dh, kDecoderHidden, S);
  dense_backward(d.z, kFeature, d.dh, kDecoderHidden, S, kFeature, kDecoderHidden, P + D.fc.w,
                 static_cast<T*>(nullptr), G + D.fc.b, dZ, kFeature, false, fresh,
                 w.transposed(D.fc.w));
}

template <class T>
void squared_error(const T* o, const T* flow, int S, T* se) {
  // Each sample's sum runs over its pixels in order; up to eight samples side by side, so
  // their chains of dependent adds overlap.
  constexpr int kTogether = 8;
  for (int s0 = 0; s0 < S; s0 += kTogether)
    simd::with_count<kTogether>(std::min(kTogether, S - s0), [&](auto count) {
      constexpr int R = decltype(count)::value;
      T acc[R] = {};
      for (int y = 0; y < kImage; ++y)
        for (int x = 0; x < kImage; ++x)
          for (int r = 0; r < R; ++r) {
            const T d = o[(s0 + r) * kPlaneFull + interior(y, x)] -
                        flow[(s0 + r) * kPixels + y * kImage + x];
            acc[r] += d * d;
          }
      for (int r = 0; r < R; ++r) se[s0 + r] = acc[r];
    });
}

template <class T>
int pixels_above_zero(const T* o, int s) {
  int n = 0;
  const T* os = o + s * kPlaneFull;
  for (int y = 0; y < kImage; ++y)
    for (int x = 0; x < kImage; ++x) n += os[interior(y, x)] > T(0);
  return n;
}

template <class T>
std::array<int, 3> pixels_masked(const T* o, const T* flow, int s, T thr) {
  std::array<int, 3> n{};
  const T* os = o + s * kPlaneFull;
  for (int y = 0; y < kImage; ++y)
    for (int x = 0; x < kImage; ++x) {
      const bool a = os[interior(y, x)] > thr, b = flow[s * kPixels + y * kImage + x] > thr;
      n[0] += a;
      n[1] += b;
      n[2] += a && b;
    }
  return n;
}

template <class T>
SourceTerms source_terms(const T* o, const T* flow, const std::uint8_t* source, int s, T thr) {
  SourceTerms t;
  const T* os = o + s * kPlaneFull;
  for (int y = 0; y < kImage; ++y)
    for (int x = 0; x < kImage; ++x) {
      const int at = s * kPixels + y * kImage + x;
      const double r = static_cast<double>(os[interior(y, x)]) - static_cast<double>(flow[at]);
      if (source[at] == 1) {
        t.self_se += r * r;
        ++t.self_pixels;
        t.self_masked += os[interior(y, x)] > thr;
      } else if (source[at] == 2) {
        t.other_se += r * r;
        ++t.other_pixels;
      }
    }
  return t;
}

#define EFFERENCE_NN_BLOCKS(T)                                                                   \
  template void visual_forward<T>(const ParamLayout&, const T*, const T*, int,                   \
                                  const std::uint64_t*, double, EncActs<T>&, const T*);          \
  template void visual_backward<T>(const ParamLayout&, const T*, T*, const T*, int, EncActs<T>&, \
                                   const T*, T, ShardWork<T>&);                                  \
  template void vector_forward<T>(const ParamLayout&, const T*, int, const T*, int,              \
                                  const std::uint64_t*, double, EncActs<T>&);                    \
  template void vector_backward<T>(const ParamLayout&, const T*, T*, int, const T*, int,         \
                                   EncActs<T>&, T*, T, ShardWork<T>&);                           \
  template void encoder_forward<T>(const ParamLayout&, const T*, const T*, const T*, const T*,   \
                                   int, const std::uint64_t*, double, EncActs<T>&, const T*);    \
  template void encoder_backward<T>(const ParamLayout&, const T*, T*, const T*, const T*,        \
                                    const T*, int, EncActs<T>&, T*, T, ShardWork<T>&);           \
  template void gate_forward<T>(const ParamLayout&, const T*, const T*, int, GateActs<T>&);      \
  template void gate_backward<T>(const ParamLayout&, const T*, T*, const T*, const GateActs<T>&, \
                                 const T*, int, T*, ShardWork<T>&);                              \
  template void fuse_forward<T>(const T*, const T*, int, T*);                                    \
  template void fuse_backward<T>(const T*, const T*, const T*, int, T*, T*);                     \
  template void decoder_forward<T>(const ParamLayout::Decoder&, const T*, int, OutputActivation, \
                                   T, DecActs<T>&);                                              \
  template void decoder_backward<T>(const ParamLayout::Decoder&, const T*, T*, int,              \
                                    const DecActs<T>&, const T*, const T*, OutputActivation, T,  \
                                    T*, ShardWork<T>&);                                          \
  template void squared_error<T>(const T*, const T*, int, T*);                                   \
  template int pixels_above_zero<T>(const T*, int);                                              \
  template std::array<int, 3> pixels_masked<T>(const T*, const T*, int, T);                      \
  template SourceTerms source_terms<T>(const T*, const T*, const std::uint8_t*, int, T);

EFFERENCE_NN_BLOCKS(float)
EFFERENCE_NN_BLOCKS(double)

}  // namespace efference::nn
