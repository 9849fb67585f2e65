#include <algorithm>
#include <cassert>
#include <cstddef>
#include <cstring>
#include <utility>

#include "nn/kernels.hpp"
#include "nn/simd.hpp"

// GCC 12 reports false -W(maybe-)uninitialized inside Eigen's AVX-512 packet code.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
// Eigen computes the input gradient of a single row (and of layers wider than the model's),
// and gives the shape of its GEMM kernel, whose order dense_input_gradient keeps otherwise.
#include <Eigen/Core>

namespace efference::nn {

// Small-batch dense layers (S <= a shard, a few rows): a GEMM library packs the whole
// (in, out) kernel on every call, which costs as much as the product itself at 8 rows.
// These loops stream the kernel once: vectorised over `out` for Y = XK and for the rank-S
// update dK += X^T dY, and over the rows for the input gradient dX = dY K^T.
namespace {
using simd::loadu;
using simd::storeu;
using simd::Vec;
constexpr int kRows = 8;
// Widest `out` the hand input gradient takes (its transposed rows of dY live on the stack);
// the model's widest is 256.
constexpr int kMaxInputGradientDepth = 512;

// Y[s][o] = sum_i X[s][i] K[i][o] for s in [0, R), o in [o0, o0 + NV * VL). Two vectors of
// `out` give 16 independent sums at 8 rows: with one, the FMA latency binds the loop.
template <class T, int R, int NV>
void dense_rows_block(const T* X, int ldx, int in, int out, const T* K, T* Y, int ldy, int o0) {
  using V = typename Vec<T>::type;
  constexpr int VL = Vec<T>::lanes;
  V acc[R][NV];
  for (int r = 0; r < R; ++r)
    for (int v = 0; v < NV; ++v) acc[r][v] = V{};
  for (int i = 0; i < in; ++i) {
    V k[NV];
    for (int v = 0; v < NV; ++v)
      k[v] = loadu<V>(K + static_cast<std::size_t>(i) * out + o0 + v * VL);
    for (int r = 0; r < R; ++r) {
      const T x = X[static_cast<std::size_t>(r) * ldx + i];
      for (int v = 0; v < NV; ++v) acc[r][v] += x * k[v];
    }
  }
  for (int r = 0; r < R; ++r)
    for (int v = 0; v < NV; ++v)
      storeu(Y + static_cast<std::size_t>(r) * ldy + o0 + v * VL, acc[r][v]);
}
// dK[i][o] (+)= sum_{r < R} X[r][i] dY[r][o] for every i and o in [o0, o0 + NV * VL), the R
// rows of dY held in registers while the rows of dK stream past; each element is summed
// over r in order, from 0 with assign.
template <class T, int R, int NV>
void dk_rows_block(const T* X, int ldx, const T* dY, int lddy, int in, int out, T* dK, int o0,
                   bool assign) {
  using V = typename Vec<T>::type;
  constexpr int VL = Vec<T>::lanes;
  V dy[R][NV];
  for (int r = 0; r < R; ++r)
    for (int v = 0; v < NV; ++v)
      dy[r][v] = loadu<V>(dY + static_cast<std::size_t>(r) * lddy + o0 + v * VL);
  for (int i = 0; i < in; ++i) {
    T* dk = dK + static_cast<std::size_t>(i) * out + o0;
    V acc[NV];
    for (int v = 0; v < NV; ++v) acc[v] = assign ? V{} : loadu<V>(dk + v * VL);
    for (int r = 0; r < R; ++r) {
      const T x = X[static_cast<std::size_t>(r) * ldx + i];
      for (int v = 0; v < NV; ++v) acc[v] += x * dy[r][v];
    }
    for (int v = 0; v < NV; ++v) storeu(dk + v * VL, acc[v]);
  }
}

// dX[s][i] (=, or += with accumulate) sum_o dY[s][o] K[i][o], eight rows s in the lanes of
// a vector and eight rows i of K at a time, in the order of Eigen's GEMM, which computed it
// before (so the same bits): Eigen takes the transposed product, i as its rows and s as its
// columns, and sums each element over o in order from zero, then adds it to dX. Only its
// one-packet micro kernel (the rows i past the last multiple of three and two packets, the
// last 16 of 256 rows in float), for columns in whole groups of four, keeps two sums, the
// even and the odd o of each 8-step, and joins them before the last depth % 8 terms.
template <class T>
void dense_input_gradient(const T* dY, int lddy, int S, int in, int out, const T* K, T* dX,
                          int lddx, bool accumulate) {
  constexpr int kLanes = 8, kBlock = 8;
  using V = typename simd::VecN<T, kLanes>::type;
  using Traits = Eigen::internal::gebp_traits<T, T>;
  constexpr int P = Traits::LhsProgress;
  const int mc3 = Traits::mr >= 3 * P ? in / (3 * P) * (3 * P) : 0;
  const int split_from = Traits::mr >= 2 * P ? mc3 + (in - mc3) / (2 * P) * (2 * P) : 0;
  const int cols4 = S / 4 * 4, peeled = out & ~7;
  assert(out <= kMaxInputGradientDepth);
  alignas(64) T dyt[kMaxInputGradientDepth * kLanes];  // dY^T of the eight rows: dyt[o * 8 + lane]
  for (int s0 = 0; s0 < S; s0 += kLanes) {
    const int R = std::min(kLanes, S - s0);
    for (int o = 0; o < out; ++o)
      for (int l = 0; l < kLanes; ++l)
        dyt[o * kLanes + l] = l < R ? dY[static_cast<std::size_t>(s0 + l) * lddy + o] : T(0);
    // Lanes whose column Eigen's one-packet kernel takes four at a time.
    V grouped;
    for (int l = 0; l < kLanes; ++l) grouped[l] = s0 + l < cols4 ? T(1) : T(0);
    for (int i0 = 0; i0 < in; i0 += kBlock) {
      const int IB = std::min(kBlock, in - i0);
      const T* k0 = K + static_cast<std::size_t>(i0) * out;
      V acc[kBlock];
      for (int b = 0; b < kBlock; ++b) acc[b] = V{};
      const bool split = peeled > 0 && i0 + IB > split_from;
      if (!split && IB == kBlock) {
        for (int o = 0; o < out; ++o) {
          const V d = simd::loadu<V>(dyt + o * kLanes);
          for (int b = 0; b < kBlock; ++b) acc[b] += k0[static_cast<std::size_t>(b) * out + o] * d;
        }
      } else if (!split) {
        for (int o = 0; o < out; ++o) {
          const V d = simd::loadu<V>(dyt + o * kLanes);
          for (int b = 0; b < IB; ++b) acc[b] += k0[static_cast<std::size_t>(b) * out + o] * d;
        }
      } else {
        V odd[kBlock], seq[kBlock];
        for (int b = 0; b < kBlock; ++b) odd[b] = seq[b] = V{};
        for (int o = 0; o < peeled; o += 2) {
          const V d0 = simd::loadu<V>(dyt + o * kLanes),
                  d1 = simd::loadu<V>(dyt + (o + 1) * kLanes);
          for (int b = 0; b < IB; ++b) {
            const T* kb = k0 + static_cast<std::size_t>(b) * out;
            acc[b] += kb[o] * d0;
            odd[b] += kb[o + 1] * d1;
            seq[b] += kb[o] * d0;
            seq[b] += kb[o + 1] * d1;
          }
        }
        for (int b = 0; b < IB; ++b) {
          const bool row_split = i0 + b >= split_from;
          const V joined = acc[b] + odd[b];
          acc[b] = row_split ? (grouped > T(0) ? joined : seq[b]) : seq[b];
        }
        for (int o = peeled; o < out; ++o) {
          const V d = simd::loadu<V>(dyt + o * kLanes);
          for (int b = 0; b < IB; ++b) acc[b] += k0[static_cast<std::size_t>(b) * out + o] * d;
        }
      }
      for (int l = 0; l < R; ++l) {
        T* row = dX + static_cast<std::size_t>(s0 + l) * lddx + i0;
        for (int b = 0; b < IB; ++b) row[b] = accumulate ? row[b] + acc[b][l] : acc[b][l];
      }
    }
  }
}
// dense_input_gradient's sums from Kt, K transposed in blocks of VL rows i (transpose_kernel),
// which the training step makes once per step: the rows i in the lanes of full vectors and
// dY[s][o] broadcast, so a vector FMA does twice the work of the one above (eight rows s in
// half a register), and each block of Kt streams contiguously. Every element is the same sum
// in the same order, the one-packet kernel's rows included (those from split_from on).
// dyt: dY^T of the R rows, dyt[o * kRows + r].
template <class T, int R, int NV>
void input_gradient_block(const T* dyt, int out, const T* Kt, int i0, bool grouped, bool split,
                          int split_from, T* dX, int lddx, bool accumulate) {
  using V = typename Vec<T>::type;
  constexpr int VL = Vec<T>::lanes;
  const T* kt = Kt + static_cast<std::size_t>(i0) * out;  // block i0 / VL
  V acc[R][NV];
  for (int r = 0; r < R; ++r)
    for (int v = 0; v < NV; ++v) acc[r][v] = V{};
  const int peeled = out & ~7;
  if (!split) {
    for (int o = 0; o < out; ++o) {
      V k[NV];
      for (int v = 0; v < NV; ++v)
        k[v] = loadu<V>(kt + (static_cast<std::size_t>(v) * out + o) * VL);
      for (int r = 0; r < R; ++r) {
        const T d = dyt[o * kRows + r];
        for (int v = 0; v < NV; ++v) acc[r][v] += d * k[v];
      }
    }
  } else if constexpr (NV == 1) {  // the one-packet rows take one vector a block
    V odd[R], seq[R];
    for (int r = 0; r < R; ++r) odd[r] = seq[r] = V{};
    for (int o = 0; o < peeled; o += 2) {
      const V k0 = loadu<V>(kt + static_cast<std::size_t>(o) * VL),
              k1 = loadu<V>(kt + static_cast<std::size_t>(o + 1) * VL);
      for (int r = 0; r < R; ++r) {
        const T d0 = dyt[o * kRows + r], d1 = dyt[(o + 1) * kRows + r];
        acc[r][0] += d0 * k0;
        odd[r] += d1 * k1;
        seq[r] += d0 * k0;
        seq[r] += d1 * k1;
      }
    }
    // Eigen's packets may be narrower than these vectors (8 floats with AVX2): split_from
    // can then fall inside the block, whose rows before it are summed in order.
    V one_packet;
    for (int l = 0; l < VL; ++l) one_packet[l] = i0 + l >= split_from ? T(1) : T(0);
    for (int r = 0; r < R; ++r)
      acc[r][0] = grouped ? (one_packet > T(0) ? acc[r][0] + odd[r] : seq[r]) : seq[r];
    for (int o = peeled; o < out; ++o) {
      const V k = loadu<V>(kt + static_cast<std::size_t>(o) * VL);
      for (int r = 0; r < R; ++r) acc[r][0] += dyt[o * kRows + r] * k;
    }
  } else {
    assert(false);
  }
  for (int r = 0; r < R; ++r)
    for (int v = 0; v < NV; ++v) {
      T* row = dX + static_cast<std::size_t>(r) * lddx + i0 + v * VL;
      storeu(row, accumulate ? loadu<V>(row) + acc[r][v] : acc[r][v]);
    }
}

// The rows s of Eigen's one-packet kernel take their columns four at a time: a group of four
// rows s is summed in the split order, the rows past the last multiple of four are not.
template <class T>
void dense_input_gradient_t(const T* dY, int lddy, int S, int in, int out, const T* Kt, T* dX,
                            int lddx, bool accumulate) {
  constexpr int VL = Vec<T>::lanes;
  using Traits = Eigen::internal::gebp_traits<T, T>;
  constexpr int P = Traits::LhsProgress;
  const int mc3 = Traits::mr >= 3 * P ? in / (3 * P) * (3 * P) : 0;
  const int split_from = Traits::mr >= 2 * P ? mc3 + (in - mc3) / (2 * P) * (2 * P) : 0;
  const int cols4 = S / 4 * 4, peeled = out & ~7;
  assert(in % VL == 0 && out <= kMaxInputGradientDepth);
  alignas(64) T dyt[kMaxInputGradientDepth * kRows];
  // Rows s in runs that are all grouped or all not (at most kRows).
  for (int s0 = 0; s0 < S;) {
    const int end = s0 < cols4 ? std::min(cols4, s0 + kRows) : std::min(S, s0 + kRows);
    const int R = end - s0;
    const bool grouped = s0 < cols4;
    for (int o = 0; o < out; ++o)
      for (int r = 0; r < R; ++r)
        dyt[o * kRows + r] = dY[static_cast<std::size_t>(s0 + r) * lddy + o];
    T* dx = dX + static_cast<std::size_t>(s0) * lddx;
    int i0 = 0;
    const auto split = [&](int rows) { return peeled > 0 && i0 + rows > split_from; };
    // Two blocks of rows i while neither holds one-packet rows.
    for (; i0 + 2 * VL <= in && !split(2 * VL); i0 += 2 * VL)
      simd::with_count<kRows>(R, [&](auto r) {
        input_gradient_block<T, decltype(r)::value, 2>(dyt, out, Kt, i0, grouped, false, split_from,
                                                       dx, lddx, accumulate);
      });
    for (; i0 < in; i0 += VL)
      simd::with_count<kRows>(R, [&](auto r) {
        input_gradient_block<T, decltype(r)::value, 1>(dyt, out, Kt, i0, grouped, split(VL),
                                                       split_from, dx, lddx, accumulate);
      });
    s0 = end;
  }
}
}  // namespace

template <class T>
void dense_forward(const T* X, int ldx, int S, int in, int out, const T* K, const T* b, T* Y,
                   int ldy, bool relu) {
  constexpr int VL = Vec<T>::lanes;
  const int ov = out / VL * VL;
  for (int s0 = 0; s0 < S; s0 += kRows) {
    const int R = std::min(kRows, S - s0);
    const T* Xs = X + static_cast<std::size_t>(s0) * ldx;
    T* Ys = Y + static_cast<std::size_t>(s0) * ldy;
    int o0 = 0;
    simd::with_count<kRows>(R, [&](auto r) {
      for (; o0 + 2 * VL <= ov; o0 += 2 * VL)
        dense_rows_block<T, decltype(r)::value, 2>(Xs, ldx, in, out, K, Ys, ldy, o0);
      for (; o0 < ov; o0 += VL)
        dense_rows_block<T, decltype(r)::value, 1>(Xs, ldx, in, out, K, Ys, ldy, o0);
    });
    for (int r = 0; r < R; ++r)  // the columns left over (out = 3 of the gate)
      for (int o = ov; o < out; ++o) {
        T acc = 0;
        for (int i = 0; i < in; ++i)
          acc +=
              Xs[static_cast<std::size_t>(r) * ldx + i] * K[static_cast<std::size_t>(i) * out + o];
        Ys[static_cast<std::size_t>(r) * ldy + o] = acc;
      }
  }
  for (int s = 0; s < S; ++s) {
    T* r = Y + static_cast<std::size_t>(s) * ldy;
    for (int o = 0; o < out; ++o) {
      const T v = r[o] + b[o];
      r[o] = relu ? (v > T(0) ? v : T(0)) : v;
    }
  }
}

template <class T>
void dense_backward(const T* X, int ldx, const T* dY, int lddy, int S, int in, int out, const T* K,
                    T* dK, T* db, T* dX, int lddx, bool accumulate, bool assign_grads,
                    const T* Kt) {
  constexpr int VL = Vec<T>::lanes;
  const int ov = out / VL * VL;
  if (dK) {
    // dK += X^T dY: a rank-S update, kRows rows of dY at a time (in order, so each element's
    // sum runs over s in order).
    for (int s0 = 0; s0 < S; s0 += kRows) {
      const int R = std::min(kRows, S - s0);
      const T* Xs = X + static_cast<std::size_t>(s0) * ldx;
      const T* dYs = dY + static_cast<std::size_t>(s0) * lddy;
      const bool assign = assign_grads && s0 == 0;
      int o0 = 0;
      for (; o0 + 2 * VL <= ov; o0 += 2 * VL)
        simd::with_count<kRows>(R, [&](auto r) {
          dk_rows_block<T, decltype(r)::value, 2>(Xs, ldx, dYs, lddy, in, out, dK, o0, assign);
        });
      for (; o0 < ov; o0 += VL)
        simd::with_count<kRows>(R, [&](auto r) {
          dk_rows_block<T, decltype(r)::value, 1>(Xs, ldx, dYs, lddy, in, out, dK, o0, assign);
        });
    }
    for (int i = 0; i < in; ++i) {
      T* dk = dK + static_cast<std::size_t>(i) * out;
      for (int o = ov; o < out; ++o) {
        T acc = assign_grads ? T(0) : dk[o];
        for (int s = 0; s < S; ++s)
          acc +=
              X[static_cast<std::size_t>(s) * ldx + i] * dY[static_cast<std::size_t>(s) * lddy + o];
        dk[o] = acc;
      }
    }
  }
  if (assign_grads) std::fill(db, db + out, T(0));
  for (int s = 0; s < S; ++s)
    for (int o = 0; o < out; ++o) db[o] += dY[static_cast<std::size_t>(s) * lddy + o];
  if (!dX) return;
  if (S > 1 && Kt && out <= kMaxInputGradientDepth)
    return dense_input_gradient_t(dY, lddy, S, in, out, Kt, dX, lddx, accumulate);
  if (S > 1 && out <= kMaxInputGradientDepth)
    return dense_input_gradient(dY, lddy, S, in, out, K, dX, lddx, accumulate);
  // One row: Eigen's matrix-vector product, with an order of its own (its sums of packets
  // reduced across lanes), which it keeps computing; and layers wider than the model's.
  using RowMat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMat, 0, Eigen::OuterStride<>> g(dY, S, out, Eigen::OuterStride<>(lddy)),
      k(K, in, out, Eigen::OuterStride<>(out));
  Eigen::Map<RowMat, 0, Eigen::OuterStride<>> dx(dX, S, in, Eigen::OuterStride<>(lddx));
  if (accumulate)
    dx.noalias() += g * k.transpose();
  else
    dx.noalias() = g * k.transpose();
}

template <class T>
void transpose_kernel(const T* K, int in, int out, T* Kt) {
  using V = typename Vec<T>::type;
  constexpr int VL = Vec<T>::lanes;
  assert(in % VL == 0);
  const int ov = out / VL * VL;
  for (int i0 = 0; i0 < in; i0 += VL) {
    T* block = Kt + static_cast<std::size_t>(i0) * out;
    for (int o0 = 0; o0 < ov; o0 += VL) {
      V r[VL];
      for (int i = 0; i < VL; ++i) r[i] = loadu<V>(K + static_cast<std::size_t>(i0 + i) * out + o0);
      simd::transpose(r);
      for (int o = 0; o < VL; ++o) storeu(block + static_cast<std::size_t>(o0 + o) * VL, r[o]);
    }
    for (int o = ov; o < out; ++o)  // the columns left over, element by element
      for (int i = 0; i < VL; ++i)
        block[static_cast<std::size_t>(o) * VL + i] = K[static_cast<std::size_t>(i0 + i) * out + o];
  }
}

template void dense_forward<float>(const float*, int, int, int, int, const float*, const float*,
                                   float*, int, bool);
template void dense_forward<double>(const double*, int, int, int, int, const double*, const double*,
                                    double*, int, bool);
template void dense_backward<float>(const float*, int, const float*, int, int, int, int,
                                    const float*, float*, float*, float*, int, bool, bool,
                                    const float*);
template void dense_backward<double>(const double*, int, const double*, int, int, int, int,
                                     const double*, double*, double*, double*, int, bool, bool,
                                     const double*);
template void transpose_kernel<float>(const float*, int, int, float*);
template void transpose_kernel<double>(const double*, int, int, double*);

}  // namespace efference::nn
