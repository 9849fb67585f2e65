// The direct 3x3 convolution on padded planes, forward and input gradient (the weight
// gradient is conv_weights.cpp's). Every kernel sums each output pixel in the same order,
// bias then input channel then tap, whatever its blocking, so blockings can change freely
// without changing a bit.
#include <algorithm>
#include <cassert>
#include <cstddef>
#ifdef __AVX512DQ__
#include <immintrin.h>
#endif
#include <mutex>
#include <type_traits>
#include <vector>

#include "nn/kernels.hpp"
#include "nn/simd.hpp"

namespace efference::nn {
namespace {

using simd::loadu;
using simd::shifted;
using simd::storeu;
using simd::Vec;

void tap_offsets(int n, int* off) {
  const int P = pitch(n);
  for (int dy = 0; dy < 3; ++dy)
    for (int dx = 0; dx < 3; ++dx) off[dy * 3 + dx] = (dy - 1) * P + (dx - 1);
}

// Per position q of a plane of side n from interior_first(n): 1 on an interior pixel, 0 on
// a border or slack one, covering every vector block of the kernels below.
template <class T>
const T* interior_mask(int n) {
  constexpr int kMaxSide = 64;
  assert(n >= 1 && n <= kMaxSide);
  static std::once_flag once[kMaxSide + 1];
  static std::vector<T> masks[kMaxSide + 1];
  std::call_once(once[n], [n] {
    const int P = pitch(n), q0 = interior_first(n);
    std::vector<T>& m = masks[n];
    m.assign(static_cast<std::size_t>(plane_size(n) - q0), T(0));
    for (int y = 1; y <= n; ++y)
      for (int x = 1; x <= n; ++x) m[static_cast<std::size_t>(y * P + x - q0)] = T(1);
  });
  return masks[n].data();
}

// Zero a plane outside [q0, end): the positions a kernel's masked stores do not reach.
template <class T>
void zero_outside(T* planes, int count, int n, int end) {
  const int q0 = interior_first(n), ps = plane_size(n);
  for (int c = 0; c < count; ++c) {
    T* p = planes + static_cast<std::size_t>(c) * ps;
    std::fill(p, p + q0, T(0));
    std::fill(p + end, p + ps, T(0));
  }
}

// The lines of [p, end), a few per call of step(), prefetched while a kernel computes.
struct Prefetch {
  const char* p = nullptr;
  const char* end = nullptr;
  int lines = 0;  // per step
  void step() {
    for (int k = 0; k < lines && p < end; ++k, p += 64) __builtin_prefetch(p, 0, 3);
  }
};

// acc[j][u] = the bias of output channel co0 + j (zero without one): a block's start.
template <class T, int CB, int NU>
[[gnu::always_inline]] inline void start_block(typename Vec<T>::type (&acc)[CB][NU], const T* b,
                                               int co0) {
  for (int j = 0; j < CB; ++j) {
    const T bj = b ? b[co0 + j] : T(0);
    for (int u = 0; u < NU; ++u) acc[j][u] = typename Vec<T>::type{} + bj;
  }
}

// The output channels of a group of packed weights (prepare_weights), and of every block.
constexpr int kPack = 8;

// acc[j][u] += wt[j] x[u]: one tap of a block, wt the tap's CB packed weights.
template <class T, int CB, int NU>
[[gnu::always_inline]] inline void tap(typename Vec<T>::type (&acc)[CB][NU], const T* wt,
                                       const typename Vec<T>::type (&x)[NU]) {
  static_assert(CB == kPack, "a block's weights are one packed group");
  for (int j = 0; j < CB; ++j) {
    const T wj = wt[j];
    for (int u = 0; u < NU; ++u) acc[j][u] += wj * x[u];
  }
}

// The direct convolution, any side: out[co][q] = bias + sum_{ci,t} w[co][ci][t] in[ci][q+off_t]
// for q over the interior span, CB output channels x NV vectors per register block. The
// vectors cross rows, so border and slack lanes are computed too and stored as zeros (the
// planes keep zero borders). w is packed (prepare_weights). Returns the end of the range it
// stored, [interior_first(n), end).
template <class T, int CB, int NV>
int conv_core(const T* in, int cin, int cout, int n, const T* w, const T* b, T* out, bool relu,
              Prefetch* pf) {
  using V = typename Vec<T>::type;
  constexpr int VL = Vec<T>::lanes;
  const int ps = plane_size(n), q0 = interior_first(n);
  const int L = round_up(interior_span(n), VL * NV);
  int off[9];
  tap_offsets(n, off);
  const T* mask = interior_mask<T>(n) - q0;
  for (int q = q0; q < q0 + L; q += VL * NV) {
    V inside[NV];
    for (int v = 0; v < NV; ++v) inside[v] = loadu<V>(mask + q + v * VL);
    for (int co0 = 0; co0 < cout; co0 += CB) {
      if (pf) pf->step();
      V acc[CB][NV];
      start_block<T>(acc, b, co0);
      for (int ci = 0; ci < cin; ++ci) {
        const T* src = in + static_cast<std::size_t>(ci) * ps + q;
        const T* wc = w + (static_cast<std::size_t>(co0) * cin + ci * CB) * 9;
        for (int t = 0; t < 9; ++t) {
          V x[NV];
          for (int v = 0; v < NV; ++v) x[v] = loadu<V>(src + off[t] + v * VL);
          tap<T>(acc, wc + t * CB, x);
        }
      }
      for (int j = 0; j < CB; ++j) {
        T* dst = out + static_cast<std::size_t>(co0 + j) * ps + q;
        for (int v = 0; v < NV; ++v) {
          V a = acc[j][v];
          if (relu) a = a > V{} ? a : V{};
          a = inside[v] != V{} ? a : V{};
          storeu(dst + v * VL, a);
        }
      }
    }
  }
  return q0 + L;
}

// One register block of the row kernels below: CB output channels x the vectors of pixels
// at q + VO..., each vector lying within one row of the interior (so no lane computes a
// border pixel and only interior pixels are stored). The same sums in the same order as
// conv_core.
template <class T, int N, int CB, int... VO>
[[gnu::noinline]] void conv_rows_block(const T* in, int cin, int cout, const T* w, const T* b,
                                       T* out, bool relu, Prefetch* pf, int q) {
  using V = typename Vec<T>::type;
  constexpr int NU = sizeof...(VO);
  constexpr int vo[NU] = {VO...};
  constexpr int ps = plane_size(N), P = pitch(N);
  for (int co0 = 0; co0 < cout; co0 += CB) {
    if (pf) pf->step();
    V acc[CB][NU];
    start_block<T>(acc, b, co0);
    for (int ci = 0; ci < cin; ++ci) {
      const T* src = in + static_cast<std::size_t>(ci) * ps + q;
      const T* wc = w + (static_cast<std::size_t>(co0) * cin + ci * CB) * 9;
#pragma GCC unroll 9
      for (int t = 0; t < 9; ++t) {
        V x[NU];
        const int ot = (t / 3 - 1) * P + t % 3 - 1;
        for (int u = 0; u < NU; ++u) x[u] = loadu<V>(src + ot + vo[u]);
        tap<T>(acc, wc + t * CB, x);
      }
    }
    for (int j = 0; j < CB; ++j) {
      T* dst = out + static_cast<std::size_t>(co0 + j) * ps + q;
      for (int u = 0; u < NU; ++u) {
        V a = acc[j][u];
        if (relu) a = a > V{} ? a : V{};
        storeu(dst + vo[u], a);
      }
    }
  }
}

// Two rows of 8 as one vector: row y in the low half, row y + 1 in the high half.
template <class T, int P>
inline typename Vec<T>::type two_rows(const T* row) {
#ifdef __AVX512DQ__
  if constexpr (std::is_same_v<T, float>)
    return reinterpret_cast<Vec<float>::type>(_mm512_insertf32x8(
        _mm512_castps256_ps512(_mm256_loadu_ps(row)), _mm256_loadu_ps(row + P), 1));
#endif
  using H = typename simd::VecN<T, Vec<T>::lanes / 2>::type;
  const H lo = loadu<H>(row), hi = loadu<H>(row + P);
  return __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
}

// One register block on 8x8 planes: CB output channels x NU vectors, vector u two rows of
// one sample's interior starting at src[u] (dst[u] for the output), so no lane computes a
// border pixel and only interior pixels are stored. The same sums in the same order as
// conv_core.
template <class T, int N, int CB, int NU>
[[gnu::noinline]] void conv_halves_block(const T* const* src0, T* const* dst0, int cin, int cout,
                                         const T* w, const T* b, bool relu, Prefetch* pf) {
  using V = typename Vec<T>::type;
  static_assert(2 * N == Vec<T>::lanes);
  constexpr int ps = plane_size(N), P = pitch(N);
  for (int co0 = 0; co0 < cout; co0 += CB) {
    if (pf) pf->step();
    V acc[CB][NU];
    start_block<T>(acc, b, co0);
    const T* src[NU];
    for (int u = 0; u < NU; ++u) src[u] = src0[u];
    for (int ci = 0; ci < cin; ++ci) {
      const T* wc = w + (static_cast<std::size_t>(co0) * cin + ci * CB) * 9;
#pragma GCC unroll 9
      for (int t = 0; t < 9; ++t) {
        V x[NU];
        const int ot = (t / 3 - 1) * P + t % 3 - 1;
        for (int u = 0; u < NU; ++u) x[u] = two_rows<T, P>(src[u] + ot);
        tap<T>(acc, wc + t * CB, x);
      }
      for (int u = 0; u < NU; ++u) src[u] += ps;
    }
    for (int j = 0; j < CB; ++j)
      for (int u = 0; u < NU; ++u) {
        V a = acc[j][u];
        if (relu) a = a > V{} ? a : V{};
        T* d = dst0[u] + static_cast<std::size_t>(co0 + j) * ps;
        storeu(d, __builtin_shufflevector(a, a, 0, 1, 2, 3, 4, 5, 6, 7));
        storeu(d + P, __builtin_shufflevector(a, a, 8, 9, 10, 11, 12, 13, 14, 15));
      }
  }
}

// Samples [0, S) of a convolution on 8x8 float planes: the S x 4 vectors of two rows each
// (conv_halves_block), three a block (24 accumulators amortise the weight broadcasts).
template <class T, int N>
void conv_halves(const T* in, int S, int cin, int cout, const T* w, const T* b, T* out, bool relu,
                 Prefetch* pf) {
  constexpr int P = pitch(N), q0 = interior_first(N), per = N / 2;
  const std::size_t is = std::size_t(cin) * plane_size(N), os = std::size_t(cout) * plane_size(N);
  const int total = S * per;
  const auto run = [&](int k, auto nu) {
    constexpr int NU = decltype(nu)::value;
    const T* src[NU];
    T* dst[NU];
    for (int u = 0; u < NU; ++u) {
      const int s = (k + u) / per, r = (k + u) % per;
      src[u] = in + s * is + q0 + 2 * r * P;
      dst[u] = out + s * os + q0 + 2 * r * P;
    }
    conv_halves_block<T, N, 8, NU>(src, dst, cin, cout, w, b, relu, pf);
  };
  int k = 0;
  for (; k + 3 <= total; k += 3) run(k, std::integral_constant<int, 3>{});
  if (k + 2 <= total)
    run(k, std::integral_constant<int, 2>{});
  else if (k < total)
    run(k, std::integral_constant<int, 1>{});
}

// One sample of a convolution on planes whose rows are one or two vectors (sides 16 and 32
// in float), in blocks of three vectors (24 accumulators amortise the weight broadcasts)
// and whole rows, so that no lane computes a border pixel; the border columns are not
// stored. Blocks on side 32 alternate between a row and a half and the half and a row after.
template <class T, int N>
void conv_rows(const T* in, int cin, int cout, const T* w, const T* b, T* out, bool relu,
               Prefetch* pf) {
  constexpr int VL = Vec<T>::lanes, P = pitch(N), q0 = interior_first(N);
  static_assert(N == VL || N == 2 * VL);
  if constexpr (N == VL) {
    // Rows 0-11 three at a time, 12-15 two at a time.
    int y = 0;
    for (; y + 3 <= 12; y += 3)
      conv_rows_block<T, N, 8, 0, P, 2 * P>(in, cin, cout, w, b, out, relu, pf, q0 + y * P);
    for (; y < N; y += 2)
      conv_rows_block<T, N, 8, 0, P>(in, cin, cout, w, b, out, relu, pf, q0 + y * P);
  } else {
    // Rows 0-29 three at a time in two blocks of three vectors, then rows 30-31 one a block.
    int y = 0;
    for (; y + 3 <= 30; y += 3) {
      conv_rows_block<T, N, 8, 0, VL, P>(in, cin, cout, w, b, out, relu, pf, q0 + y * P);
      conv_rows_block<T, N, 8, P + VL, 2 * P, 2 * P + VL>(in, cin, cout, w, b, out, relu, pf,
                                                          q0 + y * P);
    }
    for (; y < N; ++y)
      conv_rows_block<T, N, 8, 0, VL>(in, cin, cout, w, b, out, relu, pf, q0 + y * P);
  }
}

// conv_core for one output channel (the decoders' last layer): each tap row is loaded once
// and its three dx offsets formed in registers (shifted), as the weight gradient does, where
// the nine unaligned loads per tap bound the loop. The same sums in the same order.
template <class T, int NV>
int conv_core_one(const T* in, int cin, int n, const T* w, const T* b, T* out, bool relu) {
  using V = typename Vec<T>::type;
  constexpr int VL = Vec<T>::lanes;
  const int ps = plane_size(n), P = pitch(n), q0 = interior_first(n);
  const int L = round_up(interior_span(n), VL * NV);
  const T* mask = interior_mask<T>(n) - q0;
  const T bias = b ? b[0] : T(0);
  for (int q = q0; q < q0 + L; q += VL * NV) {
    V acc[NV];
    for (int v = 0; v < NV; ++v) acc[v] = V{} + bias;
    for (int ci = 0; ci < cin; ++ci) {
      const T* wc = w + static_cast<std::size_t>(ci) * 9;
      for (int dy = 0; dy < 3; ++dy) {
        const T* row = in + static_cast<std::size_t>(ci) * ps + q + (dy - 1) * P - 1;
        V r[NV + 1];
        for (int v = 0; v <= NV; ++v) r[v] = loadu<V>(row + v * VL);
        const T w0 = wc[3 * dy], w1 = wc[3 * dy + 1], w2 = wc[3 * dy + 2];
        for (int v = 0; v < NV; ++v) {
          acc[v] += w0 * r[v];
          acc[v] += w1 * shifted<1>(r[v], r[v + 1]);
          acc[v] += w2 * shifted<2>(r[v], r[v + 1]);
        }
      }
    }
    for (int v = 0; v < NV; ++v) {
      V a = acc[v];
      if (relu) a = a > V{} ? a : V{};
      const V inside = loadu<V>(mask + q + v * VL);
      a = inside != V{} ? a : V{};
      storeu(out + q + v * VL, a);
    }
  }
  return q0 + L;
}

// The weights as the kernels read them, wp: for 8 output channels at a time,
// [cout / 8][cin][9][8], the weights of 8 output channels for one input channel and tap side
// by side, so that a block's 8 broadcasts share one pointer (with eight pointers the kernels
// ran out of registers); for one output channel, [cin][9]. From w (cout, cin, 3, 3), or with
// `flip` from the layer's kernel transposed over channels and flipped (the input gradient's
// convolution: its cin is the layer's cout).
template <class T>
void prepare_weights(const T* w, int cin, int cout, bool flip, T* wp) {
  const int group = cout % kPack == 0 ? kPack : 1;
  for (int g = 0; g < cout / group; ++g)
    for (int ci = 0; ci < cin; ++ci)
      for (int t = 0; t < 9; ++t)
        for (int j = 0; j < group; ++j) {
          const std::size_t co = static_cast<std::size_t>(g) * group + j;
          wp[((static_cast<std::size_t>(g) * cin + ci) * 9 + t) * group + j] =
              flip ? w[(static_cast<std::size_t>(ci) * cout + co) * 9 + 8 - t]
                   : w[(co * cin + ci) * 9 + t];
        }
}

// The kernel for a layer: by two rows (side 8), by whole rows (sides 16 and 32), or over the
// span (other sides, double); one output channel alone (the decoders' last layer).
enum class Kernel { Halves, Rows, Span, One };

template <class T>
Kernel kernel_for(int cout, int n) {
  constexpr int VL = Vec<T>::lanes;
  if (cout % 8 != 0) return Kernel::One;
  if (!std::is_same_v<T, float>) return Kernel::Span;
  if (n == VL / 2) return Kernel::Halves;
  if (n == VL || n == 2 * VL) return Kernel::Rows;
  return Kernel::Span;
}

// Register blocks a kernel runs for S samples and 8 output channels (where the prefetch of
// `next` is spread).
template <class T>
std::size_t blocks_for(Kernel k, int S, int n) {
  constexpr int VL = Vec<T>::lanes;
  switch (k) {
    case Kernel::Halves:
      return (std::size_t(S) * (n / 2) + 2) / 3;
    case Kernel::Rows:
      return std::size_t(S) * (n == VL ? 6 : 22);  // conv_rows' blocks on sides 16 and 32
    default:
      return std::size_t(S) * round_up(interior_span(n), 2 * VL) / (2 * VL);
  }
}

// Samples [0, S) of the layer: in (S, cin planes n) -> out (S, cout planes n), wp from
// prepare_weights.
template <class T>
void conv_dispatch(const T* in, int S, int cin, int cout, int n, const T* wp, const T* b, T* out,
                   bool relu, Border border, const T* next = nullptr, std::size_t next_count = 0) {
  assert(cout % 8 == 0 || cout == 1);
  constexpr int VL = Vec<T>::lanes;
  const std::size_t ps = plane_size(n), is = cin * ps, os = cout * ps;
  const Kernel k = kernel_for<T>(cout, n);
  int end = plane_size(n);
  if (k == Kernel::One) {
    for (int s = 0; s < S; ++s)
      end = std::min(end, conv_core_one<T, 4>(in + s * is, cin, n, wp, b, out + s * os, relu));
    if (border == Border::Clear) zero_outside(out, S * cout, n, end);
    return;
  }
  // `next` spread over the register blocks, a few lines each.
  Prefetch pf;
  if (next) {
    const std::size_t lines = next_count * sizeof(T) / 64 + 1;
    const std::size_t blocks = blocks_for<T>(k, S, n) * std::size_t(cout / 8);
    pf = {reinterpret_cast<const char*>(next), reinterpret_cast<const char*>(next + next_count),
          static_cast<int>((lines + blocks - 1) / blocks) + 1};
  }
  Prefetch* p = next ? &pf : nullptr;
  if constexpr (std::is_same_v<T, float>) {
    if (k == Kernel::Halves) conv_halves<T, VL / 2>(in, S, cin, cout, wp, b, out, relu, p);
    if (k == Kernel::Rows)
      for (int s = 0; s < S; ++s)
        simd::with_value<VL, 2 * VL>(n, [&](auto side) {
          conv_rows<T, decltype(side)::value>(in + s * is, cin, cout, wp, b, out + s * os, relu, p);
        });
  }
  if (k == Kernel::Span)
    for (int s = 0; s < S; ++s)
      end = std::min(end,
                     conv_core<T, 8, 2>(in + s * is, cin, cout, n, wp, b, out + s * os, relu, p));
  // The row kernels store interior pixels only.
  if (border == Border::Clear)
    k == Kernel::Span ? zero_outside(out, S * cout, n, end) : zero_border(out, S * cout, n);
}
}  // namespace

template <class T>
void conv3x3_forward(const T* in, int S, int cin, int cout, int n, const T* w, const T* b, T* out,
                     bool relu, Border border) {
  thread_local std::vector<T> wp;  // the forward has no scratch of the caller's
  wp.resize(static_cast<std::size_t>(cout) * cin * 9);
  prepare_weights(w, cin, cout, false, wp.data());
  conv_dispatch(in, S, cin, cout, n, wp.data(), b, out, relu, border);
}

template <class T>
void conv3x3_backward_data(const T* gout, int S, int cin, int cout, int n, const T* w, T* gin,
                           T* wt, Border border, const T* next, std::size_t next_count) {
  // gin[ci][q] = sum_{co,t} w[co][ci][t] gout[co][q - off_t], and -off_t = off_{8-t}:
  // a forward convolution with the kernel transposed over channels and flipped.
  prepare_weights(w, cout, cin, true, wt);
  conv_dispatch<T>(gout, S, cout, cin, n, wt, nullptr, gin, false, border, next, next_count);
}

#define EFFERENCE_NN_CONV(T)                                                                     \
  template void conv3x3_forward<T>(const T*, int, int, int, int, const T*, const T*, T*, bool,   \
                                   Border);                                                      \
  template void conv3x3_backward_data<T>(const T*, int, int, int, int, const T*, T*, T*, Border, \
                                         const T*, std::size_t);

EFFERENCE_NN_CONV(float)
EFFERENCE_NN_CONV(double)

}  // namespace efference::nn
