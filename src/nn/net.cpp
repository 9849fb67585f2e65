#include "nn/net.hpp"

#include <omp.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <string>

#include "core/rng.hpp"
#include "nn/kernels.hpp"

namespace efference::nn {

// ---------------------------------------------------------------------------------------
// Parameter layout
// ---------------------------------------------------------------------------------------
ParamLayout::ParamLayout(AuxDecoder aux) {
  auto add = [&](const std::string& name, std::size_t n) {
    tensors.push_back({name, total, n});
    total += n;
    return tensors.back().offset;
  };
  auto conv = [&](const std::string& name, int cin, int cout) {
    Conv c;
    c.cin = cin;
    c.cout = cout;
    c.w = add(name + ".kernel", static_cast<std::size_t>(cout) * cin * 9);
    c.b = add(name + ".bias", cout);
    return c;
  };
  auto dense = [&](const std::string& name, int in, int out) {
    Dense d;
    d.in = in;
    d.out = out;
    d.w = add(name + ".kernel", static_cast<std::size_t>(in) * out);
    d.b = add(name + ".bias", out);
    return d;
  };
  const int vc[6] = {1, 8, 8, 16, 16, 32};
  for (int i = 0; i < 5; ++i)
    vconv[i] = conv("visual.conv" + std::to_string(i + 1), vc[i], vc[i + 1]);
  vfc = dense("visual.dense", 512, kFeature);
  const char* branch[2] = {"proprio", "motor"};
  const int vd[5] = {kJoints, 2 * kJoints, 4 * kJoints, 8 * kJoints, kFeature};
  for (int b = 0; b < 2; ++b)
    for (int i = 0; i < 4; ++i)
      vec[b][i] =
          dense(std::string(branch[b]) + ".dense" + std::to_string(i + 1), vd[i], vd[i + 1]);
  g1 = dense("gate.dense16", 3 * kFeature, 16);
  g2 = dense("gate.dense3", 16, 3);
  const char* dn[4] = {"decoder", "aux_visual.decoder", "aux_proprio.decoder", "aux_motor.decoder"};
  const int ndec = aux == AuxDecoder::Separate ? 4 : 1;
  for (int k = 0; k < ndec; ++k) {
    dec[k].fc = dense(std::string(dn[k]) + ".dense", kFeature, 256);
    dec[k].c1 = conv(std::string(dn[k]) + ".conv1", 1, 8);
    dec[k].c2 = conv(std::string(dn[k]) + ".conv2", 8, 1);
  }
  for (int k = ndec; k < 4; ++k) dec[k] = dec[0];
}

// ---------------------------------------------------------------------------------------
// Workspace
// ---------------------------------------------------------------------------------------
namespace {

constexpr int kDropLayers = 13;  // 7 visual, 3 proprio, 3 motor
constexpr std::size_t ps32 = plane_size(32), ps16 = plane_size(16), ps8 = plane_size(8),
                      ps4 = plane_size(4);
constexpr int kPix = kImage * kImage;

template <class T>
struct Arena {
  std::vector<T> buf;
  std::size_t used = 0;
  bool measuring = true;
  T* take(std::size_t n) {
    n = (n + 15) / 16 * 16;  // 64-byte multiples keep every buffer vector-aligned
    T* p = measuring ? nullptr : buf.data() + used;
    used += n;
    return p;
  }
};

template <class T>
struct EncActs {
  T *a1, *a2, *p1, *a3, *a4, *p2, *a5, *p3, *x5;
  T* h[2][3];  // proprio/motor hidden layers
  T* F;        // (S, 768) = [visual | proprio | motor] features
  void alloc(Arena<T>& A, int S) {
    a1 = A.take(S * 8 * ps32);
    a2 = A.take(S * 8 * ps32);
    p1 = A.take(S * 8 * ps16);
    a3 = A.take(S * 16 * ps16);
    a4 = A.take(S * 16 * ps16);
    p2 = A.take(S * 16 * ps8);
    a5 = A.take(S * 32 * ps8);
    p3 = A.take(S * 32 * ps4);
    x5 = A.take(S * 512);
    const int hw[3] = {2 * kJoints, 4 * kJoints, 8 * kJoints};
    for (int b = 0; b < 2; ++b)
      for (int i = 0; i < 3; ++i) h[b][i] = A.take(S * hw[i]);
    F = A.take(S * 3 * kFeature);
  }
};

template <class T>
struct GateActs {
  T *g1, *a, *s, *w;
  void alloc(Arena<T>& A, int S) {
    g1 = A.take(S * 16);
    a = A.take(S * 3);
    s = A.take(S * 3);
    w = A.take(S * 3);
  }
};

template <class T>
struct DecActs {
  T *z, *h, *hp, *d1, *u, *o;
  void alloc(Arena<T>& A, int S) {
    z = A.take(S * 256);
    h = A.take(S * 256);
    hp = A.take(S * ps16);
    d1 = A.take(S * 8 * ps16);
    u = A.take(S * 8 * ps32);
    o = A.take(S * ps32);
  }
};

}  // namespace

template <class T>
struct ShardWork {
  int cap = 0;
  Arena<T> A;
  T* x0;                                // (S, 1 plane 32) padded image
  EncActs<T> enc[3];                    // pass 0 (dropout off), A, B
  GateActs<T> gate[2];                  // on pass 0, on pass A
  DecActs<T> dec[5];                    // main, aux v/p/m, custom
  T *gA, *gB;                           // ping-pong gradient planes, (S, 8 planes 32)
  T* dF[3];                             // (S, 768) per pass
  T *dZ, *dh, *dx5, *dv[2];             // decoder/visual/vector scratch
  T *dw, *dg1, *da;                     // gate scratch
  T* wt;                                // transposed conv kernel scratch
  T* grad;                              // this shard's gradient buffer
  std::vector<std::uint64_t> keys;      // (kDropLayers, S) dropout keys of one pass
  std::vector<T> se, coef, wr, unused;  // per-sample scalars

  void layout(int S, std::size_t nparams, bool custom) {
    x0 = A.take(S * ps32);
    for (int p = 0; p < 3; ++p)
      if (p == 1 || custom) enc[p].alloc(A, S);
    for (int g = 0; g < 2; ++g) gate[g].alloc(A, S);
    for (int d = 0; d < 5; ++d)
      if (d < 4 || custom) dec[d].alloc(A, S);
    gA = A.take(S * 8 * ps32);
    gB = A.take(S * 8 * ps32);
    for (int p = 0; p < 3; ++p) dF[p] = (p == 1 || custom) ? A.take(S * 768) : nullptr;
    dZ = A.take(S * 256);
    dh = A.take(S * 256);
    dx5 = A.take(S * 512);
    for (int b = 0; b < 2; ++b) dv[b] = A.take(S * 256);
    dw = A.take(S * 3);
    dg1 = A.take(S * 16);
    da = A.take(S * 3);
    wt = A.take(32 * 16 * 9);
    grad = A.take(nparams);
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
    wr.assign(3 * S, T(0));
    unused.assign(3 * S, T(0));
  }
};

// ---------------------------------------------------------------------------------------
// Engine state and the building blocks of the step
// ---------------------------------------------------------------------------------------
template <class T>
struct Engine<T>::State {
  ModelOptions opts;
  ParamLayout L;
  std::vector<std::unique_ptr<ShardWork<T>>> work;
  int cap = 0;
  // Batch-level per-sample values (B, 3) and (B): the coupling between shards.
  std::vector<T> wA, wc, se_aux, dwr, se_main, se_custom, raux, rc;
  // evaluate, per sample: main-output pixels above zero; above kMaskThreshold; target pixels
  // above it; both.
  std::vector<int> active_main, masked_main, masked_flow, masked_both;
  std::array<T, 3> mean_rA{}, mean_rc{}, sum_dwr{};
  // Stop-gradient values of the last unfrozen step (gradient-check hook, freeze_detached).
  bool frozen = false;
  std::vector<T> wr_c, snap_waux, snap_laux, snap_wr;

  State(const ModelOptions& o, const ParamLayout& l) : opts(o), L(l) {}

  void ensure(int nwork, int S) {
    if (S > cap) {
      work.clear();
      cap = S;
    }
    while (static_cast<int>(work.size()) < nwork)
      work.push_back(std::make_unique<ShardWork<T>>(cap, L.total, opts.custom_fusion_pass));
  }
  void ensure_batch(int B) {
    if (static_cast<int>(se_main.size()) < B) {
      for (auto* v : {&wA, &wc, &se_aux, &dwr, &raux, &rc, &wr_c}) v->assign(3 * B, T(0));
      se_main.assign(B, T(0));
      se_custom.assign(B, T(0));
      active_main.assign(B, 0);
      masked_main.assign(B, 0);
      masked_flow.assign(B, 0);
      masked_both.assign(B, 0);
    }
  }

  T drop_scale(bool on) const { return on ? T(1) / (T(1) - T(opts.dropout)) : T(1); }

  // Encoders. keys: (kDropLayers, S) or null for dropout off.
  // x0 (S,1,32) padded image, joints/commands (S,16) -> e.F (S,768)
  void encode(const T* P, ShardWork<T>& w, EncActs<T>& e, int S, const T* joints, const T* commands,
              const std::uint64_t* keys) const {
    const std::uint32_t thr = dropout_threshold(opts.dropout);
    const T sc = drop_scale(true);
    auto drop_p = [&](T* x, int C, int n, int layer) {
      if (keys) dropout_planes(x, S, C, n, keys + layer * S, thr, sc);
    };
    const auto* c = L.vconv;
    conv3x3_forward(w.x0, S, 1, 8, 32, P + c[0].w, P + c[0].b, e.a1);
    drop_p(e.a1, 8, 32, 0);
    conv3x3_forward(e.a1, S, 8, 8, 32, P + c[1].w, P + c[1].b, e.a2);
    drop_p(e.a2, 8, 32, 1);
    maxpool2_forward(e.a2, S, 8, 32, e.p1);
    drop_p(e.p1, 8, 16, 2);
    conv3x3_forward(e.p1, S, 8, 16, 16, P + c[2].w, P + c[2].b, e.a3);
    drop_p(e.a3, 16, 16, 3);
    conv3x3_forward(e.a3, S, 16, 16, 16, P + c[3].w, P + c[3].b, e.a4);
    drop_p(e.a4, 16, 16, 4);
    maxpool2_forward(e.a4, S, 16, 16, e.p2);
    drop_p(e.p2, 16, 8, 5);
    conv3x3_forward(e.p2, S, 16, 32, 8, P + c[4].w, P + c[4].b, e.a5);
    drop_p(e.a5, 32, 8, 6);
    maxpool2_forward(e.a5, S, 32, 8, e.p3);
    // Keras flattens NHWC: index (y*4 + x)*32 + c.
    for (int s = 0; s < S; ++s)
      for (int ch = 0; ch < 32; ++ch)
        for (int y = 0; y < 4; ++y)
          for (int x = 0; x < 4; ++x)
            e.x5[s * 512 + (y * 4 + x) * 32 + ch] = e.p3[(s * 32 + ch) * ps4 + (y + 1) * 6 + x + 1];
    dense_forward(e.x5, 512, S, 512, kFeature, P + L.vfc.w, P + L.vfc.b, e.F, 768, true);
    for (int b = 0; b < 2; ++b) {
      const auto* d = L.vec[b];
      const T* in = b == 0 ? joints : commands;
      int ld = kJoints;
      for (int i = 0; i < 3; ++i) {
        dense_forward(in, ld, S, d[i].in, d[i].out, P + d[i].w, P + d[i].b, e.h[b][i], d[i].out,
                      true);
        if (keys)
          dropout_rows(e.h[b][i], S, d[i].out, d[i].out, keys + (7 + 3 * b + i) * S, thr, sc);
        in = e.h[b][i];
        ld = d[i].out;
      }
      dense_forward(in, ld, S, d[3].in, d[3].out, P + d[3].w, P + d[3].b, e.F + (b + 1) * 256, 768,
                    true);
    }
  }

  // dF (S,768), gradient at the features -> parameter grads (G) of the encoders.
  void encode_backward(const T* P, T* G, ShardWork<T>& w, EncActs<T>& e, int S, const T* joints,
                       const T* commands, T* dF, bool dropout) const {
    if (S <= 0) return;
    const T sc = drop_scale(dropout);
    const auto* c = L.vconv;
    // feature ReLU
    relu_dropout_backward(dF, e.F, static_cast<std::size_t>(S) * 768, T(1));
    dense_backward(e.x5, 512, dF, 768, S, 512, kFeature, P + L.vfc.w, G + L.vfc.w, G + L.vfc.b,
                   w.dx5, 512, false);
    T* g = w.gB;
    std::fill(g, g + S * 32 * ps4, T(0));
    for (int s = 0; s < S; ++s)
      for (int ch = 0; ch < 32; ++ch)
        for (int y = 0; y < 4; ++y)
          for (int x = 0; x < 4; ++x)
            g[(s * 32 + ch) * ps4 + (y + 1) * 6 + x + 1] = w.dx5[s * 512 + (y * 4 + x) * 32 + ch];
    maxpool2_backward(w.gB, e.a5, S, 32, 8, w.gA);
    relu_dropout_backward(w.gA, e.a5, S * 32 * ps8, sc);
    conv3x3_backward_weights(w.gA, e.p2, S, 16, 32, 8, G + c[4].w, G + c[4].b);
    conv3x3_backward_data(w.gA, S, 16, 32, 8, P + c[4].w, w.gB, w.wt);
    relu_dropout_backward(w.gB, e.p2, S * 16 * ps8, sc);
    maxpool2_backward(w.gB, e.a4, S, 16, 16, w.gA);
    relu_dropout_backward(w.gA, e.a4, S * 16 * ps16, sc);
    conv3x3_backward_weights(w.gA, e.a3, S, 16, 16, 16, G + c[3].w, G + c[3].b);
    conv3x3_backward_data(w.gA, S, 16, 16, 16, P + c[3].w, w.gB, w.wt);
    relu_dropout_backward(w.gB, e.a3, S * 16 * ps16, sc);
    conv3x3_backward_weights(w.gB, e.p1, S, 8, 16, 16, G + c[2].w, G + c[2].b);
    conv3x3_backward_data(w.gB, S, 8, 16, 16, P + c[2].w, w.gA, w.wt);
    relu_dropout_backward(w.gA, e.p1, S * 8 * ps16, sc);
    maxpool2_backward(w.gA, e.a2, S, 8, 32, w.gB);
    relu_dropout_backward(w.gB, e.a2, S * 8 * ps32, sc);
    conv3x3_backward_weights(w.gB, e.a1, S, 8, 8, 32, G + c[1].w, G + c[1].b);
    conv3x3_backward_data(w.gB, S, 8, 8, 32, P + c[1].w, w.gA, w.wt);
    relu_dropout_backward(w.gA, e.a1, S * 8 * ps32, sc);
    conv3x3_backward_weights(w.gA, w.x0, S, 1, 8, 32, G + c[0].w, G + c[0].b);
    for (int b = 0; b < 2; ++b) {
      const auto* d = L.vec[b];
      const T* in0 = b == 0 ? joints : commands;
      T* gcur = dF + (b + 1) * 256;
      int ldg = 768;
      for (int i = 3; i >= 0; --i) {
        const T* X = i == 0 ? in0 : e.h[b][i - 1];
        const int ldx = i == 0 ? kJoints : d[i].in;
        T* gprev = i == 0 ? nullptr : (gcur == w.dv[0] ? w.dv[1] : w.dv[0]);
        dense_backward(X, ldx, gcur, ldg, S, d[i].in, d[i].out, P + d[i].w, G + d[i].w, G + d[i].b,
                       gprev, d[i].in, false);
        if (i > 0) relu_dropout_backward(gprev, e.h[b][i - 1], S * d[i].in, sc);
        gcur = gprev;
        ldg = i > 0 ? d[i].in : 0;
      }
    }
  }

  // F (S,768) -> gate activations, g.w (S,3)
  void gate_forward(const T* P, const T* F, GateActs<T>& g, int S) const {
    dense_forward(F, 768, S, 768, 16, P + L.g1.w, P + L.g1.b, g.g1, 16, false);
    dense_forward(g.g1, 16, S, 16, 3, P + L.g2.w, P + L.g2.b, g.a, 3, false);
    softmax_sigmoid_forward(g.a, S, g.s, g.w);
  }
  // dw (S,3) -> dF += ..., parameter grads
  void gate_backward(const T* P, T* G, const T* F, GateActs<T>& g, ShardWork<T>& w, int S,
                     const T* dw, T* dF) const {
    softmax_sigmoid_backward(dw, g.s, g.w, S, w.da);
    dense_backward(g.g1, 16, w.da, 3, S, 16, 3, P + L.g2.w, G + L.g2.w, G + L.g2.b, w.dg1, 16,
                   false);
    dense_backward(F, 768, w.dg1, 16, S, 768, 16, P + L.g1.w, G + L.g1.w, G + L.g1.b, dF, 768,
                   true);
  }

  // z (S,256) in d.z -> d.o (S,1 plane 32)
  // In training the last activation is opts.output; otherwise relu.
  void decode(const T* P, const ParamLayout::Decoder& D, DecActs<T>& d, int S,
              bool train = false) const {
    dense_forward(d.z, 256, S, 256, 256, P + D.fc.w, P + D.fc.b, d.h, 256, true);
    pack_planes(d.h, S, 16, d.hp);
    conv3x3_forward(d.hp, S, 1, 8, 16, P + D.c1.w, P + D.c1.b, d.d1);
    upsample2_forward(d.d1, S, 8, 16, d.u);
    const bool leaky = train && opts.output == OutputActivation::Leaky;
    conv3x3_forward(d.u, S, 8, 1, 32, P + D.c2.w, P + D.c2.b, d.o, !leaky);
    if (leaky) leaky_relu_forward(d.o, static_cast<std::size_t>(S) * ps32, T(opts.output_slope));
  }
  // Per-sample squared error of d.o against flow (S, 1024).
  static void squared_error(const DecActs<T>& d, const T* flow, int S, T* se) {
    for (int s = 0; s < S; ++s) {
      T acc = 0;
      const T* o = d.o + s * ps32;
      for (int y = 0; y < kImage; ++y)
        for (int x = 0; x < kImage; ++x) {
          const T r = o[(y + 1) * 34 + x + 1] - flow[s * kPix + y * kImage + x];
          acc += r * r;
        }
      se[s] = acc;
    }
  }
  static int pixels_above_zero(const DecActs<T>& d, int s) {
    int n = 0;
    const T* o = d.o + s * ps32;
    for (int y = 0; y < kImage; ++y)
      for (int x = 0; x < kImage; ++x) n += o[(y + 1) * 34 + x + 1] > T(0);
    return n;
  }
  // Pixels of sample s above the attenuation threshold in the output, in the target, in both.
  static std::array<int, 3> pixels_masked(const DecActs<T>& d, const T* flow, int s) {
    std::array<int, 3> n{};
    const T* o = d.o + s * ps32;
    const T thr = T(kMaskThreshold);
    for (int y = 0; y < kImage; ++y)
      for (int x = 0; x < kImage; ++x) {
        const bool a = o[(y + 1) * 34 + x + 1] > thr, b = flow[s * kPix + y * kImage + x] > thr;
        n[0] += a;
        n[1] += b;
        n[2] += a && b;
      }
    return n;
  }
  // Gradient of sum_s c_s * SE_s through the decoder -> dZ (S,256) (overwritten).
  void decode_backward(const T* P, T* G, const ParamLayout::Decoder& D, DecActs<T>& d,
                       ShardWork<T>& w, int S, const T* flow, const T* c, int cstride,
                       T* dZ) const {
    if (S <= 0) return;
    T* go = w.gA;
    std::fill(go, go + S * ps32, T(0));
    for (int s = 0; s < S; ++s) {
      const T k = T(2) * c[s * cstride];
      for (int y = 0; y < kImage; ++y)
        for (int x = 0; x < kImage; ++x) {
          const int q = (y + 1) * 34 + x + 1;
          go[s * ps32 + q] = k * (d.o[s * ps32 + q] - flow[s * kPix + y * kImage + x]);
        }
    }
    if (opts.output == OutputActivation::Leaky)
      leaky_relu_backward(go, d.o, static_cast<std::size_t>(S) * ps32, T(opts.output_slope));
    else
      relu_dropout_backward(go, d.o, S * ps32, T(1));
    conv3x3_backward_weights(go, d.u, S, 8, 1, 32, G + D.c2.w, G + D.c2.b);
    conv3x3_backward_data(go, S, 8, 1, 32, P + D.c2.w, w.gB, w.wt);
    upsample2_backward(w.gB, S, 8, 16, w.gA);
    relu_dropout_backward(w.gA, d.d1, S * 8 * ps16, T(1));
    conv3x3_backward_weights(w.gA, d.hp, S, 1, 8, 16, G + D.c1.w, G + D.c1.b);
    conv3x3_backward_data(w.gA, S, 1, 8, 16, P + D.c1.w, w.gB, w.wt);
    unpack_planes(w.gB, S, 16, w.dh);
    relu_dropout_backward(w.dh, d.h, S * 256, T(1));
    dense_backward(d.z, 256, w.dh, 256, S, 256, 256, P + D.fc.w, G + D.fc.w, G + D.fc.b, dZ, 256,
                   false);
  }

  static void fuse(const T* F, const T* wts, int wstride, int S, T* z) {
    for (int s = 0; s < S; ++s) {
      const T* f = F + s * 768;
      const T* wk = wts + s * wstride;
      for (int i = 0; i < 256; ++i)
        z[s * 256 + i] = f[i] * wk[0] + f[256 + i] * wk[1] + f[512 + i] * wk[2];
    }
  }
  // dF += w dZ; dw (S,3) = <dZ, F_k>
  static void fuse_backward(const T* F, const T* wts, const T* dZ, int S, T* dF, T* dw) {
    for (int s = 0; s < S; ++s)
      for (int k = 0; k < 3; ++k) {
        T dot = 0;
        const T wk = wts[s * 3 + k];
        for (int i = 0; i < 256; ++i) {
          const T g = dZ[s * 256 + i];
          dot += g * F[s * 768 + k * 256 + i];
          dF[s * 768 + k * 256 + i] += wk * g;
        }
        dw[s * 3 + k] = dot;
      }
  }

  void make_keys(ShardWork<T>& w, std::uint64_t seed, int first, int S, int pass) const {
    for (int l = 0; l < kDropLayers; ++l)
      for (int s = 0; s < S; ++s)
        w.keys[l * S + s] =
            derive_seed(seed, "dropout",
                        {static_cast<std::uint64_t>(first + s), static_cast<std::uint64_t>(pass),
                         static_cast<std::uint64_t>(l)});
  }
};

template <class T>
Engine<T>::Engine(const ModelOptions& opts, const ParamLayout& layout)
    : st_(std::make_unique<State>(opts, layout)) {}
template <class T>
Engine<T>::~Engine() = default;
template <class T>
Engine<T>::Engine(Engine&&) noexcept = default;
template <class T>
Engine<T>& Engine<T>::operator=(Engine&&) noexcept = default;

template <class T>
void Engine<T>::freeze_detached(bool on) {
  st_->frozen = on;
}

template <class T>
std::size_t Engine<T>::workspace_bytes() const {
  std::size_t b = 0;
  for (const auto& w : st_->work) b += w->A.buf.size() * sizeof(T);
  return b;
}

// ---------------------------------------------------------------------------------------
// Training step: three parallel phases over fixed shards with batch-level reductions
// (in sample order) between them, where the as-coded regulariser couples the samples.
// ---------------------------------------------------------------------------------------
template <class T>
LossTerms Engine<T>::train_step(const T* P, const BatchT<T>& batch, std::uint64_t seed, T* grads) {
  State& S = *st_;
  const ModelOptions& o = S.opts;
  const int B = batch.size;
  assert(B > 0 && batch.flow);
  const int shard_cap = (B + kShards - 1) / kShards;
  S.ensure(kShards, shard_cap);
  S.ensure_batch(B);
  const bool custom = o.custom_fusion_pass;
  const T alpha = T(o.alpha), beta = T(o.beta);
  const int enc_aux = custom ? 2 : 1;  // pass whose features feed the aux heads
  auto first_of = [&](int sh) { return sh * (B / kShards) + std::min(sh, B % kShards); };
  auto size_of = [&](int sh) { return B / kShards + (sh < B % kShards ? 1 : 0); };
  const bool frozen = S.frozen && static_cast<int>(S.snap_waux.size()) == 3 * B;
  // The weights of the aux term, and the stop-gradient quantities.
  const T* waux = frozen && !o.aux_weight_gradient ? S.snap_waux.data()
                  : custom                         ? S.wc.data()
                                                   : S.wA.data();
  auto laux = [&](int b, int k) {
    return frozen ? S.snap_laux[3 * b + k] : S.se_aux[3 * b + k] / T(kPix);
  };

  // Phase 1: encoders, gates, aux heads forward and backward.
#pragma omp parallel for schedule(static)
  for (int sh = 0; sh < kShards; ++sh) {
    ShardWork<T>& w = *S.work[sh];
    const int n = size_of(sh), f = first_of(sh);
    if (n == 0) continue;
    T* G = w.grad;
    std::fill(G, G + S.L.total, T(0));
    const T* J = batch.joints + f * kJoints;
    const T* C = batch.commands + f * kJoints;
    const T* Y = batch.flow + f * kPix;
    pack_planes(batch.image + f * kPix, n, kImage, w.x0);
    for (int p = 0; p < 3; ++p)
      if (w.dF[p]) std::fill(w.dF[p], w.dF[p] + n * 768, T(0));
    if (custom) {
      S.encode(P, w, w.enc[0], n, J, C, nullptr);
      S.gate_forward(P, w.enc[0].F, w.gate[0], n);
      std::copy(w.gate[0].w, w.gate[0].w + 3 * n, S.wc.begin() + 3 * f);
    }
    S.make_keys(w, seed, f, n, 1);
    S.encode(P, w, w.enc[1], n, J, C, w.keys.data());
    S.gate_forward(P, w.enc[1].F, w.gate[1], n);
    std::copy(w.gate[1].w, w.gate[1].w + 3 * n, S.wA.begin() + 3 * f);
    if (custom) {
      S.make_keys(w, seed, f, n, 2);
      S.encode(P, w, w.enc[2], n, J, C, w.keys.data());
    }
    EncActs<T>& ea = w.enc[enc_aux];
    T* dFaux = w.dF[enc_aux];
    T* se = w.se.data();
    for (int k = 0; k < 3; ++k) {
      DecActs<T>& d = w.dec[1 + k];
      for (int s = 0; s < n; ++s)
        std::copy(ea.F + s * 768 + k * 256, ea.F + s * 768 + (k + 1) * 256, d.z + s * 256);
      S.decode(P, S.L.dec[1 + k], d, n, true);
      State::squared_error(d, Y, n, se);
      for (int s = 0; s < n; ++s) S.se_aux[3 * (f + s) + k] = se[s];
      // d(alpha * w_k * SE_k) / d out: coefficient alpha * w_k per sample
      T* coef = w.coef.data();
      for (int s = 0; s < n; ++s) coef[s] = alpha * waux[3 * (f + s) + k];
      S.decode_backward(P, G, S.L.dec[1 + k], d, w, n, Y, coef, 1, w.dZ);
      for (int s = 0; s < n; ++s)
        for (int i = 0; i < 256; ++i) dFaux[s * 768 + k * 256 + i] += w.dZ[s * 256 + i];
    }
    for (int s = 0; s < n; ++s)
      for (int k = 0; k < 3; ++k) {
        const T a = S.wA[3 * (f + s) + k], c = custom ? S.wc[3 * (f + s) + k] : T(0);
        const T ra = a - reg_target(a), rc = c - reg_target(c);
        S.raux[3 * (f + s) + k] = beta * ra * ra;
        S.rc[3 * (f + s) + k] = beta * rc * rc;
      }
  }
  for (int k = 0; k < 3; ++k) {
    T sa = 0, scc = 0;
    for (int b = 0; b < B; ++b) sa += S.raux[3 * b + k], scc += S.rc[3 * b + k];
    S.mean_rA[k] = sa / T(B);
    S.mean_rc[k] = scc / T(B);
  }
  // The regularised weights: w' = regul(w) for pass A (and the constant custom-pass ones).
  auto regul = [&](const T* wv, const T* mean, int b, int k) -> T {
    const T x = wv[3 * b + k];
    switch (o.regulariser) {
      case Regulariser::AsCoded:
        return x - mean[k];
      case Regulariser::Paper: {
        const T l = laux(b, k);  // the sample's per-pixel aux loss, no gradient
        return x - beta * (x - reg_target(l));
      }
      case Regulariser::None:
        break;
    }
    return x;
  };

  // Phase 2: main decoder on the regularised fusion, custom-fusion term.
#pragma omp parallel for schedule(static)
  for (int sh = 0; sh < kShards; ++sh) {
    ShardWork<T>& w = *S.work[sh];
    const int n = size_of(sh), f = first_of(sh);
    if (n == 0) continue;
    T* G = w.grad;
    const T* Y = batch.flow + f * kPix;
    T *wr = w.wr.data(), *se = w.se.data(), *one = w.coef.data();
    for (int s = 0; s < n; ++s) {
      one[s] = T(1);
      for (int k = 0; k < 3; ++k) wr[3 * s + k] = regul(S.wA.data(), S.mean_rA.data(), f + s, k);
    }
    DecActs<T>& d = w.dec[0];
    State::fuse(w.enc[1].F, wr, 3, n, d.z);
    S.decode(P, S.L.dec[0], d, n, true);
    State::squared_error(d, Y, n, se);
    for (int s = 0; s < n; ++s) S.se_main[f + s] = se[s];
    S.decode_backward(P, G, S.L.dec[0], d, w, n, Y, one, 1, w.dZ);
    State::fuse_backward(w.enc[1].F, wr, w.dZ, n, w.dF[1], S.dwr.data() + 3 * f);
    if (custom) {
      for (int s = 0; s < n; ++s)
        for (int k = 0; k < 3; ++k) {
          const int i = 3 * (f + s) + k;
          S.wr_c[i] = wr[3 * s + k] =
              frozen ? S.snap_wr[i] : regul(S.wc.data(), S.mean_rc.data(), f + s, k);
        }
      DecActs<T>& dc = w.dec[4];
      State::fuse(w.enc[0].F, wr, 3, n, dc.z);
      S.decode(P, S.L.dec[0], dc, n, true);
      State::squared_error(dc, Y, n, se);
      for (int s = 0; s < n; ++s) S.se_custom[f + s] = se[s];
      S.decode_backward(P, G, S.L.dec[0], dc, w, n, Y, one, 1, w.dZ);
      State::fuse_backward(w.enc[0].F, wr, w.dZ, n, w.dF[0], w.unused.data());
    }
  }
  for (int k = 0; k < 3; ++k) {
    T sum = 0;
    for (int b = 0; b < B; ++b) sum += S.dwr[3 * b + k];
    S.sum_dwr[k] = sum;
  }

  // Phase 3: regulariser and gate backward, encoders backward.
#pragma omp parallel for schedule(static)
  for (int sh = 0; sh < kShards; ++sh) {
    ShardWork<T>& w = *S.work[sh];
    const int n = size_of(sh), f = first_of(sh);
    if (n == 0) continue;
    T* G = w.grad;
    const T* J = batch.joints + f * kJoints;
    const T* C = batch.commands + f * kJoints;
    for (int s = 0; s < n; ++s)
      for (int k = 0; k < 3; ++k) {
        const int b = f + s;
        const T g = S.dwr[3 * b + k];
        T dwa = g;
        if (o.regulariser == Regulariser::AsCoded) {
          // w'_b = w_b - (1/B) sum_c beta (w_c - t(w_c))^2
          const T x = S.wA[3 * b + k];
          dwa = g - S.sum_dwr[k] / T(B) * T(2) * beta * (x - reg_target(x)) *
                        (T(1) - reg_target_deriv(x));
        } else if (o.regulariser == Regulariser::Paper) {
          dwa = (T(1) - beta) * g;
        }
        if (!custom && o.aux_weight_gradient) dwa += alpha * S.se_aux[3 * b + k];
        w.dw[3 * s + k] = dwa;
      }
    S.gate_backward(P, G, w.enc[1].F, w.gate[1], w, n, w.dw, w.dF[1]);
    if (custom && o.aux_weight_gradient) {
      for (int s = 0; s < n; ++s)
        for (int k = 0; k < 3; ++k) w.dw[3 * s + k] = alpha * S.se_aux[3 * (f + s) + k];
      S.gate_backward(P, G, w.enc[0].F, w.gate[0], w, n, w.dw, w.dF[0]);
    }
    S.encode_backward(P, G, w, w.enc[1], n, J, C, w.dF[1], true);
    if (custom) {
      S.encode_backward(P, G, w, w.enc[2], n, J, C, w.dF[2], true);
      S.encode_backward(P, G, w, w.enc[0], n, J, C, w.dF[0], false);
    }
  }

  // Reduce the shard gradients in shard order: each element's sum has a fixed order.
  const std::size_t np = S.L.total;
  const std::ptrdiff_t nblk = static_cast<std::ptrdiff_t>((np + 4095) / 4096);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t blk = 0; blk < nblk; ++blk) {
    const std::size_t lo = static_cast<std::size_t>(blk) * 4096, hi = std::min(np, lo + 4096);
    for (std::size_t i = lo; i < hi; ++i) {
      T acc = S.work[0]->grad[i];
      for (int sh = 1; sh < kShards; ++sh)
        if (size_of(sh) > 0) acc += S.work[sh]->grad[i];
      grads[i] = acc;
    }
  }

  if (!frozen) {
    S.snap_waux.assign(waux, waux + 3 * B);
    S.snap_wr.assign(S.wr_c.begin(), S.wr_c.begin() + 3 * B);
    S.snap_laux.resize(3 * B);
    for (int i = 0; i < 3 * B; ++i) S.snap_laux[i] = S.se_aux[i] / T(kPix);
  }
  LossTerms lt;
  lt.count = B;
  for (int b = 0; b < B; ++b) {
    double aux = 0;
    for (int k = 0; k < 3; ++k) {
      lt.aux_se[k] += double(S.se_aux[3 * b + k]);
      lt.miw_sum[k] += double(waux[3 * b + k]);
      aux += double(waux[3 * b + k]) * double(S.se_aux[3 * b + k]);
    }
    lt.main_se += double(S.se_main[b]);
    if (custom) lt.custom_se += double(S.se_custom[b]);
    lt.total += double(S.se_main[b]) + o.alpha * aux + (custom ? double(S.se_custom[b]) : 0.0);
  }
  return lt;
}

// ---------------------------------------------------------------------------------------
// Evaluation and prediction: dropout off, chunks of kChunk samples.
// ---------------------------------------------------------------------------------------
template <class T>
LossTerms Engine<T>::evaluate(const T* P, const BatchT<T>& batch) {
  State& S = *st_;
  const int B = batch.size;
  assert(batch.flow);
  const int nchunks = (B + kChunk - 1) / kChunk;
  S.ensure(std::max(kShards, omp_get_max_threads()), std::max(S.cap, kChunk));
  S.ensure_batch(B);
#pragma omp parallel for schedule(static)
  for (int ch = 0; ch < nchunks; ++ch) {
    ShardWork<T>& w = *S.work[omp_get_thread_num()];
    const int f = ch * kChunk, n = std::min(kChunk, B - f);
    const T* Y = batch.flow + f * kPix;
    pack_planes(batch.image + f * kPix, n, kImage, w.x0);
    EncActs<T>& e = w.enc[1];
    S.encode(P, w, e, n, batch.joints + f * kJoints, batch.commands + f * kJoints, nullptr);
    S.gate_forward(P, e.F, w.gate[1], n);
    T* se = w.se.data();
    for (int k = 0; k < 3; ++k) {
      DecActs<T>& d = w.dec[1 + k];
      for (int s = 0; s < n; ++s)
        std::copy(e.F + s * 768 + k * 256, e.F + s * 768 + (k + 1) * 256, d.z + s * 256);
      S.decode(P, S.L.dec[1 + k], d, n);
      State::squared_error(d, Y, n, se);
      for (int s = 0; s < n; ++s) S.se_aux[3 * (f + s) + k] = se[s];
    }
    State::fuse(e.F, w.gate[1].w, 3, n, w.dec[0].z);
    S.decode(P, S.L.dec[0], w.dec[0], n);
    State::squared_error(w.dec[0], Y, n, se);
    for (int s = 0; s < n; ++s) {
      S.se_main[f + s] = se[s];
      S.active_main[f + s] = State::pixels_above_zero(w.dec[0], s);
      const auto m = State::pixels_masked(w.dec[0], Y, s);
      S.masked_main[f + s] = m[0];
      S.masked_flow[f + s] = m[1];
      S.masked_both[f + s] = m[2];
      for (int k = 0; k < 3; ++k) S.wA[3 * (f + s) + k] = w.gate[1].w[3 * s + k];
    }
  }
  LossTerms lt;
  lt.count = B;
  for (int b = 0; b < B; ++b) {
    double aux = 0;
    for (int k = 0; k < 3; ++k) {
      lt.aux_se[k] += double(S.se_aux[3 * b + k]);
      lt.miw_sum[k] += double(S.wA[3 * b + k]);
      aux += double(S.wA[3 * b + k]) * double(S.se_aux[3 * b + k]);
    }
    lt.main_se += double(S.se_main[b]);
    lt.main_active += S.active_main[b];
    lt.main_masked += S.masked_main[b];
    lt.flow_masked += S.masked_flow[b];
    lt.both_masked += S.masked_both[b];
    lt.total += double(S.se_main[b]) + S.opts.alpha * aux;
  }
  return lt;
}

template <class T>
void Engine<T>::predict(const T* P, const BatchT<T>& batch, T* flow_out, T* miw_out,
                        const std::array<T, 3>* weights) {
  State& S = *st_;
  const int B = batch.size;
  const int nchunks = (B + kChunk - 1) / kChunk;
  S.ensure(std::max(kShards, omp_get_max_threads()), std::max(S.cap, kChunk));
#pragma omp parallel for schedule(static)
  for (int ch = 0; ch < nchunks; ++ch) {
    ShardWork<T>& w = *S.work[omp_get_thread_num()];
    const int f = ch * kChunk, n = std::min(kChunk, B - f);
    pack_planes(batch.image + f * kPix, n, kImage, w.x0);
    EncActs<T>& e = w.enc[1];
    S.encode(P, w, e, n, batch.joints + f * kJoints, batch.commands + f * kJoints, nullptr);
    S.gate_forward(P, e.F, w.gate[1], n);
    if (miw_out) std::copy(w.gate[1].w, w.gate[1].w + 3 * n, miw_out + 3 * f);
    if (weights) {
      T wv[3 * kChunk];
      for (int s = 0; s < n; ++s)
        for (int k = 0; k < 3; ++k) wv[3 * s + k] = (*weights)[k];
      State::fuse(e.F, wv, 3, n, w.dec[0].z);
    } else {
      State::fuse(e.F, w.gate[1].w, 3, n, w.dec[0].z);
    }
    S.decode(P, S.L.dec[0], w.dec[0], n);
    if (flow_out) unpack_planes(w.dec[0].o, n, kImage, flow_out + f * kPix);
  }
}

template class Engine<float>;
template class Engine<double>;

// ---------------------------------------------------------------------------------------
// FLOP counts, as torch_reference.py analytic_macs (x2)
// ---------------------------------------------------------------------------------------
namespace {
struct Macs {
  double E, G, D, first;
};
Macs macs() {
  auto conv = [](double h, double w, double ci, double co) { return h * w * co * ci * 9; };
  const double vis = conv(32, 32, 1, 8) + conv(32, 32, 8, 8) + conv(16, 16, 8, 16) +
                     conv(16, 16, 16, 16) + conv(8, 8, 16, 32) + 512.0 * 256;
  const double n = kJoints;
  const double vec = n * 2 * n + 2 * n * 4 * n + 4 * n * 8 * n + 8 * n * 256;
  const double G = 768.0 * 16 + 16 * 3;
  const double D = 256.0 * 256 + conv(16, 16, 1, 8) + conv(32, 32, 8, 1);
  return {vis + 2 * vec, G, D, conv(32, 32, 1, 8) + 2 * n * 2 * n};
}
}  // namespace

double train_flops(const ModelOptions& o) {
  const Macs m = macs();
  if (!o.custom_fusion_pass) {
    const double fwd = m.E + m.G + 4 * m.D;
    return 2 * (3 * fwd - m.first);
  }
  const double fwd = 3 * m.E + 2 * m.G + 5 * m.D;
  double bwd = 2 * (3 * m.E + m.G + 5 * m.D) - 3 * m.first;
  if (o.aux_weight_gradient) bwd += 2 * m.G;  // the dropout-off gate is differentiated too
  return 2 * (fwd + bwd);
}

double predict_flops() {
  const Macs m = macs();
  return 2 * (m.E + m.G + m.D);
}

}  // namespace efference::nn
