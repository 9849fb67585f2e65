// Model's passes: workspaces, the three-phase training step, evaluate and predict. The layers
// are layers.hpp's; the regularisers kernels.hpp's whole-batch forms, which the gradient
// checks test.
#include "nn/passes.hpp"

#include <omp.h>

#include <algorithm>
#include <cassert>

#include "core/huge_pages.hpp"
#include "nn/kernels.hpp"
#include "nn/layers.hpp"
#include "nn/shard_sum.hpp"
#include "nn/workspace.hpp"

namespace efference::nn {

namespace {

// The samples [first, first + size) of the batch that one shard or chunk holds.
struct Range {
  int first = 0, size = 0;
};

// kShards near-equal ranges in sample order (the first B % kShards one larger).
Range shard_range(int B, int shard) {
  const int base = B / kShards, extra = B % kShards;
  return {shard * base + std::min(shard, extra), base + (shard < extra ? 1 : 0)};
}

}  // namespace

template <class T>
struct Passes<T>::State {
  ModelOptions opts;
  ParamLayout L;
  std::vector<std::unique_ptr<ShardWork<T>>> work;
  int cap = 0;
  ShardSum<T> shard_sum;
  std::vector<const ShardWork<T>*> nonempty;  // the training step's shards with samples
  // Batch-level per-sample values, (B, kModalities) or (B): the coupling between shards.
  // wA, wc: gate outputs of pass A and of the dropout-off pass; wr, wr_c their regularised
  // forms; laux the per-pixel aux losses (the Paper regulariser's target); dwr the gradient
  // at wr, dwA at wA.
  std::vector<T> wA, wc, wr, wr_c, laux, se_aux, dwr, dwA, se_main, se_custom;
  // evaluate, per sample: main-output pixels above zero; above the mask threshold; target pixels
  // above it; both.
  std::vector<int> active_main, masked_main, masked_flow, masked_both;
  std::vector<SourceTerms> source;  // evaluate with a source map, per sample
  // Stop-gradient values of the last unfrozen step (gradient-check hook, freeze_detached).
  bool frozen = false;
  std::vector<T> snap_waux, snap_laux, snap_wr;
  // The dense kernels whose input gradient the step takes, transposed (transpose_kernel) at
  // their offsets: dense_backward's fast path, shared by the shards.
  HugeVector<T> kt;
  std::vector<const ParamLayout::Dense*> transposed;

  State(const ModelOptions& o, const ParamLayout& l) : opts(o), L(l) {
    const auto add = [&](const ParamLayout::Dense& d) {
      for (const auto* t : transposed)
        if (t->w == d.w) return;  // Shared aux heads alias the main decoder
      transposed.push_back(&d);
    };
    add(L.vfc);
    for (const auto& branch : L.vec)
      for (int i = 1; i < kVectorLayers; ++i) add(branch[i]);  // the first takes no dX
    add(L.g1);
    add(L.g2);
    for (const auto& d : L.dec) add(d.fc);
  }
  void transpose_dense(const T* P) {
    kt.resize(L.total);
    const int n = static_cast<int>(transposed.size());
#pragma omp parallel for schedule(dynamic)
    for (int k = 0; k < n; ++k) {
      const ParamLayout::Dense& d = *transposed[static_cast<std::size_t>(k)];
      transpose_kernel(P + d.w, d.in, d.out, kt.data() + d.w);
    }
  }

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
      for (auto* v : {&wA, &wc, &wr, &wr_c, &laux, &se_aux, &dwr, &dwA})
        v->assign(kModalities * B, T(0));
      se_main.assign(B, T(0));
      se_custom.assign(B, T(0));
      active_main.assign(B, 0);
      masked_main.assign(B, 0);
      masked_flow.assign(B, 0);
      masked_both.assign(B, 0);
      source.assign(B, SourceTerms{});
    }
  }

  // The training step's pieces, in the order train_step calls them.
  bool frozen_for(int B) const {
    return frozen && static_cast<int>(snap_waux.size()) == kModalities * B;
  }
  // The weights of the alpha-weighted aux term.
  const T* aux_weights(bool frz) const {
    if (frz && !opts.aux_weight_gradient) return snap_waux.data();
    return opts.custom_fusion_pass ? wc.data() : wA.data();
  }
  void encode_and_aux_heads(const T* P, const BatchT<T>& batch, std::uint64_t seed, Range r,
                            bool frz, ShardWork<T>& w);
  void regularise_forward(int B, bool frz);
  void main_and_custom_heads(const T* P, const BatchT<T>& batch, Range r, ShardWork<T>& w);
  void regularise_backward(int B);
  void gates_and_encoders_backward(const T* P, const BatchT<T>& batch, Range r, ShardWork<T>& w);
  void snapshot_detached(int B, const T* waux);
  LossTerms sum_losses(int B, const T* waux, bool custom) const;

  // Aux head k of chunk r on the features F: its decoder forward and squared errors.
  void aux_head_forward(const T* P, int k, const T* F, const T* flow, Range r, OutputActivation out,
                        ShardWork<T>& w) {
    DecActs<T>& d = w.dec[kHeadAux + k];
    for (int s = 0; s < r.size; ++s)
      std::copy(F + s * kFused + k * kFeature, F + s * kFused + (k + 1) * kFeature,
                d.z + s * kFeature);
    decoder_forward(L.dec[kHeadAux + k], P, r.size, out, T(opts.output_slope), d);
    squared_error(d.o, flow, r.size, w.se.data());
    for (int s = 0; s < r.size; ++s) se_aux[kModalities * (r.first + s) + k] = w.se[s];
  }
  // The dropout-off forward of evaluate and predict: encoders and gate on pass A's buffers.
  void plain_forward(const T* P, const BatchT<T>& batch, Range r, ShardWork<T>& w) const {
    pack_planes(batch.image + r.first * kPixels, r.size, kImage, w.x0);
    encoder_forward(L, P, w.x0, batch.joints + r.first * kJoints,
                    batch.commands + r.first * kJoints, r.size, nullptr, opts.dropout,
                    w.enc[kPassA]);
    gate_forward(L, P, w.enc[kPassA].F, r.size, w.gate[1]);
  }
};

// Phase 1: the encoder passes, the gates, the aux heads forward and backward.
template <class T>
void Passes<T>::State::encode_and_aux_heads(const T* P, const BatchT<T>& batch, std::uint64_t seed,
                                            Range r, bool frz, ShardWork<T>& w) {
  const int S = r.size, f = r.first;
  const bool custom = opts.custom_fusion_pass;
  const T* J = batch.joints + f * kJoints;
  const T* C = batch.commands + f * kJoints;
  const T* Y = batch.flow + f * kPixels;
  w.begin_gradient(L);
  pack_planes(batch.image + f * kPixels, S, kImage, w.x0);
  for (T* dF : w.dF)
    if (dF) std::fill(dF, dF + S * kFused, T(0));
  if (custom) {
    encoder_forward(L, P, w.x0, J, C, S, nullptr, opts.dropout, w.enc[kPassPlain]);
    gate_forward(L, P, w.enc[kPassPlain].F, S, w.gate[0]);
    std::copy(w.gate[0].w, w.gate[0].w + kModalities * S, wc.begin() + kModalities * f);
  }
  // The masked passes take the first convolution from the dropout-off one.
  const T* conv1 = custom ? w.enc[kPassPlain].a1 : nullptr;
  dropout_keys(seed, f, S, kPassA, w.keys.data());
  encoder_forward(L, P, w.x0, J, C, S, w.keys.data(), opts.dropout, w.enc[kPassA], conv1);
  gate_forward(L, P, w.enc[kPassA].F, S, w.gate[1]);
  std::copy(w.gate[1].w, w.gate[1].w + kModalities * S, wA.begin() + kModalities * f);
  if (custom) {
    dropout_keys(seed, f, S, kPassB, w.keys.data());
    encoder_forward(L, P, w.x0, J, C, S, w.keys.data(), opts.dropout, w.enc[kPassB], conv1);
  }
  // The aux heads read pass B's features when there is one.
  const int aux_pass = custom ? kPassB : kPassA;
  const T* waux = aux_weights(frz);
  for (int k = 0; k < kModalities; ++k) {
    aux_head_forward(P, k, w.enc[aux_pass].F, Y, r, opts.output, w);
    // d(alpha * w_k * SE_k) / d out: coefficient alpha * w_k per sample
    for (int s = 0; s < S; ++s) w.coef[s] = T(opts.alpha) * waux[kModalities * (f + s) + k];
    decoder_backward(L.dec[kHeadAux + k], P, w.grad, S, w.dec[kHeadAux + k], Y, w.coef.data(),
                     opts.output, T(opts.output_slope), w.dZ, w);
    T* dF = w.dF[aux_pass];
    for (int s = 0; s < S; ++s)
      for (int i = 0; i < kFeature; ++i)
        dF[s * kFused + k * kFeature + i] += w.dZ[s * kFeature + i];
  }
}

// Between phases 1 and 2: wr = regul(wA) over the whole batch (the as-coded form couples
// the samples), and the custom pass's constant regul(wc).
template <class T>
void Passes<T>::State::regularise_forward(int B, bool frz) {
  const T beta = T(opts.beta);
  const bool custom = opts.custom_fusion_pass && !frz;
  const int n = kModalities * B;
  switch (opts.regulariser) {
    case Regulariser::AsCoded:
      regulariser_ascoded_forward(wA.data(), B, beta, wr.data());
      if (custom) regulariser_ascoded_forward(wc.data(), B, beta, wr_c.data());
      break;
    case Regulariser::Paper:
      // The sample's per-pixel aux loss, no gradient.
      for (int i = 0; i < n; ++i) laux[i] = frz ? snap_laux[i] : se_aux[i] / T(kPixels);
      regulariser_paper_forward(wA.data(), laux.data(), B, beta, wr.data());
      if (custom) regulariser_paper_forward(wc.data(), laux.data(), B, beta, wr_c.data());
      break;
    case Regulariser::None:
      std::copy(wA.begin(), wA.begin() + n, wr.begin());
      if (custom) std::copy(wc.begin(), wc.begin() + n, wr_c.begin());
      break;
  }
  if (opts.custom_fusion_pass && frz) std::copy(snap_wr.begin(), snap_wr.begin() + n, wr_c.begin());
}

// Phase 2: the main decoder on the regularised fusion, and the custom-fusion term.
template <class T>
void Passes<T>::State::main_and_custom_heads(const T* P, const BatchT<T>& batch, Range r,
                                             ShardWork<T>& w) {
  const int S = r.size, f = r.first, m = kModalities * f;
  const T* Y = batch.flow + f * kPixels;
  const T slope = T(opts.output_slope);
  T* one = w.coef.data();
  std::fill(one, one + S, T(1));
  DecActs<T>& d = w.dec[kHeadMain];
  fuse_forward(w.enc[kPassA].F, wr.data() + m, S, d.z);
  decoder_forward(L.dec[kHeadMain], P, S, opts.output, slope, d);
  squared_error(d.o, Y, S, se_main.data() + f);
  decoder_backward(L.dec[kHeadMain], P, w.grad, S, d, Y, one, opts.output, slope, w.dZ, w);
  fuse_backward(w.enc[kPassA].F, wr.data() + m, w.dZ, S, w.dF[kPassA], dwr.data() + m);
  if (!opts.custom_fusion_pass) return;
  // w is a constant here: no gradient reaches the gate from this term.
  DecActs<T>& dc = w.dec[kHeadCustom];
  fuse_forward(w.enc[kPassPlain].F, wr_c.data() + m, S, dc.z);
  decoder_forward(L.dec[kHeadMain], P, S, opts.output, slope, dc);
  squared_error(dc.o, Y, S, se_custom.data() + f);
  decoder_backward(L.dec[kHeadMain], P, w.grad, S, dc, Y, one, opts.output, slope, w.dZ, w);
  fuse_backward(w.enc[kPassPlain].F, wr_c.data() + m, w.dZ, S, w.dF[kPassPlain],
                static_cast<T*>(nullptr));
}

// Between phases 2 and 3: dwA = d regul / dwA applied to dwr, over the whole batch.
template <class T>
void Passes<T>::State::regularise_backward(int B) {
  const T beta = T(opts.beta);
  switch (opts.regulariser) {
    case Regulariser::AsCoded:
      regulariser_ascoded_backward(wA.data(), dwr.data(), B, beta, dwA.data());
      break;
    case Regulariser::Paper:
      regulariser_paper_backward(dwr.data(), B, beta, dwA.data());
      break;
    case Regulariser::None:
      std::copy(dwr.begin(), dwr.begin() + kModalities * B, dwA.begin());
      break;
  }
}

// Phase 3: the gates backward (pass A's, and the dropout-off one's when its w takes the aux
// term's gradient), then every encoder pass backward.
template <class T>
void Passes<T>::State::gates_and_encoders_backward(const T* P, const BatchT<T>& batch, Range r,
                                                   ShardWork<T>& w) {
  const int S = r.size, f = r.first;
  const bool custom = opts.custom_fusion_pass;
  const T alpha = T(opts.alpha);
  const T* J = batch.joints + f * kJoints;
  const T* C = batch.commands + f * kJoints;
  for (int i = 0; i < kModalities * S; ++i) {
    T g = dwA[kModalities * f + i];
    if (!custom && opts.aux_weight_gradient) g += alpha * se_aux[kModalities * f + i];
    w.dw[i] = g;
  }
  gate_backward(L, P, w.grad, w.enc[kPassA].F, w.gate[1], w.dw, S, w.dF[kPassA], w);
  if (custom && opts.aux_weight_gradient) {
    for (int i = 0; i < kModalities * S; ++i) w.dw[i] = alpha * se_aux[kModalities * f + i];
    gate_backward(L, P, w.grad, w.enc[kPassPlain].F, w.gate[0], w.dw, S, w.dF[kPassPlain], w);
  }
  const T masked = T(1) / (T(1) - T(opts.dropout));
  encoder_backward(L, P, w.grad, w.x0, J, C, S, w.enc[kPassA], w.dF[kPassA], masked, w);
  if (custom) {
    encoder_backward(L, P, w.grad, w.x0, J, C, S, w.enc[kPassB], w.dF[kPassB], masked, w);
    encoder_backward(L, P, w.grad, w.x0, J, C, S, w.enc[kPassPlain], w.dF[kPassPlain], T(1), w);
  }
  w.end_gradient(L);
}

template <class T>
void Passes<T>::State::snapshot_detached(int B, const T* waux) {
  const int n = kModalities * B;
  snap_waux.assign(waux, waux + n);
  snap_wr.assign(wr_c.begin(), wr_c.begin() + n);
  snap_laux.resize(n);
  for (int i = 0; i < n; ++i) snap_laux[i] = se_aux[i] / T(kPixels);
}

// The loss of eq. (1) as optimised, from the per-sample sums (in double, in sample order).
template <class T>
LossTerms Passes<T>::State::sum_losses(int B, const T* waux, bool custom) const {
  LossTerms lt;
  lt.count = B;
  for (int b = 0; b < B; ++b) {
    double aux = 0;
    for (int k = 0; k < kModalities; ++k) {
      const int i = kModalities * b + k;
      lt.aux_se[k] += double(se_aux[i]);
      lt.miw_sum[k] += double(waux[i]);
      aux += double(waux[i]) * double(se_aux[i]);
    }
    lt.main_se += double(se_main[b]);
    if (custom) lt.custom_se += double(se_custom[b]);
    lt.total += double(se_main[b]) + opts.alpha * aux + (custom ? double(se_custom[b]) : 0.0);
  }
  return lt;
}

template <class T>
Passes<T>::Passes(const ModelOptions& opts, const ParamLayout& layout)
    : st_(std::make_unique<State>(opts, layout)) {}
template <class T>
Passes<T>::~Passes() = default;
template <class T>
Passes<T>::Passes(Passes&&) noexcept = default;
template <class T>
Passes<T>& Passes<T>::operator=(Passes&&) noexcept = default;

template <class T>
void Passes<T>::freeze_detached(bool on) {
  st_->frozen = on;
}

template <class T>
std::size_t Passes<T>::workspace_bytes() const {
  std::size_t b = 0;
  for (const auto& w : st_->work) b += w->A.buf.size() * sizeof(T);
  return b;
}

// Three parallel phases over fixed shards, with batch-level steps in sample order between
// them where the regulariser couples the samples.
template <class T>
LossTerms Passes<T>::train_step(const T* P, const BatchT<T>& batch, std::uint64_t seed, T* grads) {
  State& st = *st_;
  const int B = batch.size;
  assert(B > 0 && batch.flow);
  st.ensure(kShards, (B + kShards - 1) / kShards);
  st.ensure_batch(B);
  st.transpose_dense(P);
  for (auto& w : st.work) w->kt = st.kt.data();
  const bool frz = st.frozen_for(B);
  const auto each_shard = [&](auto&& phase) {
#pragma omp parallel for schedule(static)
    for (int sh = 0; sh < kShards; ++sh) {
      const Range r = shard_range(B, sh);
      if (r.size > 0) phase(r, *st.work[sh]);
    }
  };
  each_shard([&](Range r, ShardWork<T>& w) { st.encode_and_aux_heads(P, batch, seed, r, frz, w); });
  st.regularise_forward(B, frz);
  each_shard([&](Range r, ShardWork<T>& w) { st.main_and_custom_heads(P, batch, r, w); });
  st.regularise_backward(B);
  each_shard([&](Range r, ShardWork<T>& w) { st.gates_and_encoders_backward(P, batch, r, w); });
  st.nonempty.clear();
  for (int sh = 0; sh < kShards; ++sh)
    if (shard_range(B, sh).size > 0) st.nonempty.push_back(st.work[sh].get());
  st.shard_sum.run(st.L, st.nonempty, grads);
  const T* waux = st.aux_weights(frz);
  if (!frz) st.snapshot_detached(B, waux);
  return st.sum_losses(B, waux, st.opts.custom_fusion_pass);
}

// Evaluation and prediction: dropout off, chunks of kChunk samples, one workspace a thread.
template <class T>
LossTerms Passes<T>::evaluate(const T* P, const BatchT<T>& batch, float mask_threshold) {
  State& st = *st_;
  const int B = batch.size;
  assert(batch.flow);
  const int nchunks = (B + kChunk - 1) / kChunk;
  st.ensure(std::max(kShards, omp_get_max_threads()), std::max(st.cap, kChunk));
  st.ensure_batch(B);
#pragma omp parallel for schedule(static)
  for (int ch = 0; ch < nchunks; ++ch) {
    ShardWork<T>& w = *st.work[omp_get_thread_num()];
    const Range r{ch * kChunk, std::min(kChunk, B - ch * kChunk)};
    const T* Y = batch.flow + r.first * kPixels;
    st.plain_forward(P, batch, r, w);
    const T* F = w.enc[kPassA].F;
    for (int k = 0; k < kModalities; ++k)
      st.aux_head_forward(P, k, F, Y, r, OutputActivation::Relu, w);
    DecActs<T>& d = w.dec[kHeadMain];
    fuse_forward(F, w.gate[1].w, r.size, d.z);
    decoder_forward(st.L.dec[kHeadMain], P, r.size, OutputActivation::Relu, T(0), d);
    squared_error(d.o, Y, r.size, st.se_main.data() + r.first);
    for (int s = 0; s < r.size; ++s) {
      const int b = r.first + s;
      st.active_main[b] = pixels_above_zero(d.o, s);
      const auto m = pixels_masked(d.o, Y, s, T(mask_threshold));
      st.masked_main[b] = m[0];
      st.masked_flow[b] = m[1];
      st.masked_both[b] = m[2];
      if (batch.source)
        st.source[b] = source_terms(d.o, Y, batch.source + r.first * kPixels, s, T(mask_threshold));
      for (int k = 0; k < kModalities; ++k)
        st.wA[kModalities * b + k] = w.gate[1].w[kModalities * s + k];
    }
  }
  LossTerms lt = st.sum_losses(B, st.wA.data(), false);
  for (int b = 0; b < B; ++b) {
    lt.main_active += st.active_main[b];
    lt.main_masked += st.masked_main[b];
    lt.flow_masked += st.masked_flow[b];
    lt.both_masked += st.masked_both[b];
    if (batch.source) {
      const SourceTerms& t = st.source[b];
      lt.self_se += t.self_se;
      lt.other_se += t.other_se;
      lt.self_pixels += t.self_pixels;
      lt.other_pixels += t.other_pixels;
      lt.self_masked += t.self_masked;
    }
  }
  return lt;
}

template <class T>
void Passes<T>::predict(const T* P, const BatchT<T>& batch, std::span<const Weighting> weights,
                        std::span<T* const> flow_out, T* miw_out) {
  assert(weights.size() == flow_out.size());
  State& st = *st_;
  const int B = batch.size;
  const int nchunks = (B + kChunk - 1) / kChunk;
  st.ensure(std::max(kShards, omp_get_max_threads()), std::max(st.cap, kChunk));
#pragma omp parallel for schedule(static)
  for (int ch = 0; ch < nchunks; ++ch) {
    ShardWork<T>& w = *st.work[omp_get_thread_num()];
    const Range r{ch * kChunk, std::min(kChunk, B - ch * kChunk)};
    st.plain_forward(P, batch, r, w);
    const T* gate_w = w.gate[1].w;
    if (miw_out) std::copy(gate_w, gate_w + kModalities * r.size, miw_out + kModalities * r.first);
    // The encoders and the gate do not depend on the weighting: one pass serves them all.
    for (std::size_t c = 0; c < weights.size(); ++c) {
      T given[kModalities * kChunk];
      const Weighting& wc = weights[c];
      for (int s = 0; wc.sets && s < r.size; ++s) {
        const std::array<float, 3>& set = wc.sets[wc.per_sample ? r.first + s : 0];
        std::copy(set.begin(), set.end(), given + kModalities * s);
      }
      DecActs<T>& d = w.dec[kHeadMain];
      fuse_forward(w.enc[kPassA].F, wc.sets ? given : gate_w, r.size, d.z);
      decoder_forward(st.L.dec[kHeadMain], P, r.size, OutputActivation::Relu, T(0), d);
      if (flow_out[c]) unpack_planes(d.o, r.size, kImage, flow_out[c] + r.first * kPixels);
    }
  }
}

template class Passes<float>;
template class Passes<double>;

}  // namespace efference::nn
