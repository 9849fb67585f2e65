#pragma once
// The activations and scratch of one shard (training) or one chunk (evaluate, predict),
// carved from one arena so a step allocates nothing. Shapes are per call of S samples;
// "planes n" are the padded planes of kernels.hpp.
#include <algorithm>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/huge_pages.hpp"
#include "nn/kernels.hpp"
#include "nn/passes.hpp"

namespace efference::nn {

// Sides of the visual pyramid and the scalars of one padded plane of each.
inline constexpr int kSideFull = kImage, kSideHalf = kImage / 2, kSideQuarter = kImage / 4;
inline constexpr int kSideMap = kVisualMap;  // the last pooled map
inline constexpr std::size_t kPlaneFull = plane_size(kSideFull), kPlaneHalf = plane_size(kSideHalf),
                             kPlaneQuarter = plane_size(kSideQuarter),
                             kPlaneMap = plane_size(kSideMap);

// Dropout layers of one encoder pass: the 7 visual activations, then 3 per vector branch.
inline constexpr int kVisualDropLayers = 7;
inline constexpr int kVectorHidden = kVectorLayers - 1;  // hidden layers of a vector branch
inline constexpr int kDropLayers = kVisualDropLayers + 2 * kVectorHidden;

// Encoder passes and decoder heads of the training step.
enum Pass : int { kPassPlain = 0, kPassA = 1, kPassB = 2 };        // dropout off; the two masked
enum Head : int { kHeadMain = 0, kHeadAux = 1, kHeadCustom = 4 };  // aux k at kHeadAux + k

template <class T>
struct Arena {
  HugeVector<T> buf;
  std::size_t used = 0;
  bool measuring = true;
  T* take(std::size_t n) {
    n = (n + 15) / 16 * 16;  // 64-byte multiples keep every buffer vector-aligned
    T* p = measuring ? nullptr : buf.data() + used;
    used += n;
    return p;
  }
};

// The inputs of the three pools (conv2, conv4, conv5 after dropout): read only by the pools'
// forward pass, so every encoder pass of a shard writes the same buffers (the backward pass
// routes through the pools' codes).
template <class T>
struct PoolInputs {
  T *a2, *a4, *a5;
  void alloc(Arena<T>& A, int S) {
    a2 = A.take(S * kVisualChannels[2] * kPlaneFull);
    a4 = A.take(S * kVisualChannels[4] * kPlaneHalf);
    a5 = A.take(S * kVisualChannels[5] * kPlaneQuarter);
  }
};

template <class T>
struct EncActs {
  // visual: conv1, conv2, pool, conv3, conv4, pool, conv5, pool, NHWC flatten; a2, a4 and a5
  // are the shard's PoolInputs
  T *a1, *a2, *p1, *a3, *a4, *p2, *a5, *p3, *x5;
  // the pools' window codes (maxpool2_forward_code), (S, C, m, m) bytes each
  std::uint8_t *k1, *k2, *k3;
  T* h[2][kVectorHidden];   // proprio/motor hidden layers
  T* dh[2][kVectorHidden];  // the gradients at them (kept to the step's end: DenseWgrad)
  T* F;                     // (S, kFused) = [visual | proprio | motor] features
  void alloc(Arena<T>& A, int S, const PoolInputs<T>& pools) {
    const auto bytes = [&](int C, int m) {
      return reinterpret_cast<std::uint8_t*>(A.take((S * C * m * m + sizeof(T) - 1) / sizeof(T)));
    };
    a1 = A.take(S * kVisualChannels[1] * kPlaneFull);
    a2 = pools.a2;
    p1 = A.take(S * kVisualChannels[2] * kPlaneHalf);
    a3 = A.take(S * kVisualChannels[3] * kPlaneHalf);
    a4 = pools.a4;
    p2 = A.take(S * kVisualChannels[4] * kPlaneQuarter);
    a5 = pools.a5;
    p3 = A.take(S * kVisualChannels[5] * kPlaneMap);
    k1 = bytes(kVisualChannels[2], kSideHalf);
    k2 = bytes(kVisualChannels[4], kSideQuarter);
    k3 = bytes(kVisualChannels[5], kSideMap);
    x5 = A.take(S * kVisualFlat);
    for (int b = 0; b < 2; ++b)
      for (int i = 0; i < kVectorHidden; ++i) {
        h[b][i] = A.take(S * kVectorWidths[i + 1]);
        dh[b][i] = A.take(S * kVectorWidths[i + 1]);
      }
    F = A.take(S * kFused);
  }
};

template <class T>
struct GateActs {
  T *g1, *a, *s, *w;  // hidden (S, kGateHidden); logits, sigmoid, softmax (S, kModalities)
  T *dg1, *da;        // the gradients at g1 and a (kept to the step's end: DenseWgrad)
  void alloc(Arena<T>& A, int S) {
    g1 = A.take(S * kGateHidden);
    a = A.take(S * kModalities);
    s = A.take(S * kModalities);
    w = A.take(S * kModalities);
    dg1 = A.take(S * kGateHidden);
    da = A.take(S * kModalities);
  }
};

template <class T>
struct DecActs {
  // z (S, kFeature) in; dense h; h as one plane; conv1; upsampled; output (S, 1 plane full);
  // the gradient at h. z and dh are the decoder's own, kept to the step's end (DenseWgrad).
  // The rest is only read by the head's own backward pass, which follows its forward pass
  // at once, so the heads of a workspace share it (`share`): it stays in cache instead of
  // five heads' planes being written to memory every step.
  T *z, *h, *hp, *d1, *u, *o, *dh;
  void alloc(Arena<T>& A, int S, const DecActs* share) {
    z = A.take(S * kFeature);
    dh = A.take(S * kDecoderHidden);
    if (share) {
      h = share->h, hp = share->hp, d1 = share->d1, u = share->u, o = share->o;
      return;
    }
    h = A.take(S * kDecoderHidden);
    hp = A.take(S * kPlaneHalf);
    d1 = A.take(S * kDecoderChannels * kPlaneHalf);
    u = A.take(S * kDecoderChannels * kPlaneFull);
    o = A.take(S * kPlaneFull);
  }
};

// A dense layer's weight gradient dK += X^T dY of one call in a shard, left for after the
// step's last phase: ShardSum (shard_sum.hpp) sums every shard's calls of a kernel in one
// pass, in the order and with the bits of per-shard buffers summed in shard order, without
// writing those buffers. X and dY must live until then.
template <class T>
struct DenseWgrad {
  std::size_t w = 0;  // offset of the kernel (in, out)
  int in = 0, out = 0;
  const T* X = nullptr;
  int ldx = 0;
  const T* dY = nullptr;
  int lddy = 0, S = 0;
};

template <class T>
struct ShardWork {
  int cap = 0;
  Arena<T> A;
  T* x0;                              // (S, 1 plane full) padded image
  PoolInputs<T> pools;                // shared by the passes
  EncActs<T> enc[3];                  // per Pass
  GateActs<T> gate[2];                // on kPassPlain, on kPassA
  DecActs<T> dec[5];                  // per Head, sharing their scratch planes
  T *gA, *gB;                         // ping-pong gradient planes, (S, 8 planes full): the widest
  T* dF[3];                           // (S, kFused) per Pass
  T *dZ, *dx5;                        // decoder/visual scratch
  T* dw;                              // gate scratch
  T* wt;                              // transposed conv kernel scratch
  T* grad;                            // this shard's gradient buffer (see begin_gradient)
  const T* kt = nullptr;              // the step's dense kernels transposed (transpose_dense)
  std::vector<std::uint64_t> keys;    // (kDropLayers, S) dropout keys of one pass
  std::vector<DenseWgrad<T>> wgrads;  // this step's dense weight gradients, in call order
  std::vector<T> se, coef;            // per-sample scalars

  void layout(int S, std::size_t nparams, bool custom) {
    x0 = A.take(S * kPlaneFull);
    pools.alloc(A, S);
    for (int p = 0; p < 3; ++p)
      if (p == kPassA || custom) enc[p].alloc(A, S, pools);
    for (int g = 0; g < 2; ++g) gate[g].alloc(A, S);
    for (int d = 0; d < 5; ++d)
      if (d < kHeadCustom || custom) dec[d].alloc(A, S, d > 0 ? &dec[0] : nullptr);
    gA = A.take(S * kVisualChannels[1] * kPlaneFull);
    gB = A.take(S * kVisualChannels[1] * kPlaneFull);
    for (int p = 0; p < 3; ++p) dF[p] = (p == kPassA || custom) ? A.take(S * kFused) : nullptr;
    dZ = A.take(S * kFeature);
    dx5 = A.take(S * kVisualFlat);
    dw = A.take(S * kModalities);
    wt = A.take(kVisualChannels[5] * kVisualChannels[4] * 9);
    grad = A.take(nparams);
  }
  // The gradient buffer is never cleared: the first write of a tensor in a step assigns
  // (0 + x, the bits of adding to a cleared buffer) and later ones add. begin_gradient starts
  // a step; first_write(w, b) says whether the layer with those tensor offsets is written for
  // the first time (and marks both); end_gradient zeroes the tensors no layer wrote.
  void begin_gradient(const ParamLayout& L) {
    if (offsets.empty())
      for (const auto& t : L.tensors) offsets.push_back(t.offset);
    written.assign(offsets.size(), 0);
    wgrads.clear();
  }
  // The dense layer D's weight gradient from X (S, D.in) and dY (S, D.out), left for later
  // (DenseWgrad); marks D's bias as first written or not, as first_write.
  bool defer_wgrad(const ParamLayout::Dense& D, const T* X, int ldx, const T* dY, int lddy, int S) {
    wgrads.push_back({D.w, D.in, D.out, X, ldx, dY, lddy, S});
    return first_write(D.w, D.b);
  }
  // Dense kernel w's transpose (transpose_kernel), if the step made one.
  const T* transposed(std::size_t w_offset) const { return kt ? kt + w_offset : nullptr; }
  bool first_write(std::size_t w_offset, std::size_t b_offset) {
    const bool fresh = mark(w_offset);
    [[maybe_unused]] const bool bias_fresh = mark(b_offset);
    assert(fresh == bias_fresh);
    return fresh;
  }
  void end_gradient(const ParamLayout& L) {
    for (std::size_t i = 0; i < written.size(); ++i)
      if (!written[i])
        std::fill(grad + L.tensors[i].offset, grad + L.tensors[i].offset + L.tensors[i].size, T(0));
  }

  ShardWork(int S, std::size_t nparams, bool custom) : cap(S) {
    layout(S, nparams, custom);
    A.buf.assign(A.used, T(0));
    A.measuring = false;
    A.used = 0;
    layout(S, nparams, custom);
    keys.assign(static_cast<std::size_t>(kDropLayers) * S, 0);
    se.assign(S, T(0));
    coef.assign(S, T(0));
  }

 private:
  std::vector<std::size_t> offsets;  // of ParamLayout::tensors, ascending
  std::vector<std::uint8_t> written;
  bool mark(std::size_t offset) {
    const auto it = std::lower_bound(offsets.begin(), offsets.end(), offset);
    assert(it != offsets.end() && *it == offset);
    std::uint8_t& flag = written[static_cast<std::size_t>(it - offsets.begin())];
    const bool fresh = flag == 0;
    flag = 1;
    return fresh;
  }
};

}  // namespace efference::nn
