#include "nn/kernels.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#ifdef __AVX512F__
#include <immintrin.h>
#endif
#include <mutex>
#include <type_traits>
#include <vector>

#include "core/rng.hpp"
#include "nn/simd.hpp"

namespace efference::nn {
namespace {

using simd::loadu;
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

// concat(a, b)[k .. k+lanes): the row shifted by k pixels (valignd), so a tap row is loaded
// once and its three dx offsets are formed in registers.
template <int K>
inline Vec<float>::type shifted(const Vec<float>::type& a, const Vec<float>::type& b) {
#ifdef __AVX512F__
  // GCC makes the shuffle below a vpermt2ps, which overwrites a source (a register copy
  // each) and has a longer latency; valignd is the same lanes.
  static_assert(sizeof(Vec<float>::type) == sizeof(__m512i));
#pragma GCC diagnostic push
  // GCC 12 takes the intrinsic's undefined pass-through vector for an uninitialised read.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  return reinterpret_cast<Vec<float>::type>(
      _mm512_alignr_epi32(reinterpret_cast<__m512i>(b), reinterpret_cast<__m512i>(a), K));
#pragma GCC diagnostic pop
#else
  return __builtin_shufflevector(a, b, K, K + 1, K + 2, K + 3, K + 4, K + 5, K + 6, K + 7, K + 8,
                                 K + 9, K + 10, K + 11, K + 12, K + 13, K + 14, K + 15);
#endif
}
template <int K>
inline Vec<double>::type shifted(const Vec<double>::type& a, const Vec<double>::type& b) {
  return __builtin_shufflevector(a, b, K, K + 1, K + 2, K + 3, K + 4, K + 5, K + 6, K + 7);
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

// Core of the direct convolution: out[co][q] = bias + sum_{ci,t} w[co][ci][t] in[ci][q+off_t]
// for q over the interior span, CB output channels x NV vectors of pixels of each of NS
// samples per register block (samples in_stride and out_stride scalars apart). Every output
// is the same sum in the same order whatever the blocking; two samples of one vector each
// waste fewer lanes on 8x8 planes, whose span is 80 pixels. Returns the end of the range it
// stored, [interior_first(n), end).
template <class T, int CB, int NV, int NS = 1>
int conv_core(const T* in, int cin, int cout, int n, const T* w, const T* b, T* out, bool relu,
              Prefetch* pf, std::size_t in_stride = 0, std::size_t out_stride = 0) {
  using V = typename Vec<T>::type;
  constexpr int VL = Vec<T>::lanes, NU = NS * NV;
  const int ps = plane_size(n), q0 = interior_first(n);
  const int L = round_up(interior_span(n), VL * NV);
  int off[9];
  tap_offsets(n, off);
  const T* mask = interior_mask<T>(n) - q0;
  // Vector u of a block: sample u / NV, pixels q + (u % NV) VL.
  const auto at = [&](int u, std::size_t stride) { return (u / NV) * stride + (u % NV) * VL; };
  for (int q = q0; q < q0 + L; q += VL * NV) {
    // Border and slack outputs are stored as zeros, so the planes keep zero borders.
    V inside[NV];
    for (int v = 0; v < NV; ++v) inside[v] = loadu<V>(mask + q + v * VL);
    for (int co0 = 0; co0 < cout; co0 += CB) {
      if (pf) pf->step();
      V acc[CB][NU];
      for (int j = 0; j < CB; ++j) {
        const T bj = b ? b[co0 + j] : T(0);
        for (int u = 0; u < NU; ++u) acc[j][u] = V{} + bj;
      }
      for (int ci = 0; ci < cin; ++ci) {
        const T* src = in + static_cast<std::size_t>(ci) * ps + q;
        const T* wc = w + (static_cast<std::size_t>(co0) * cin + ci) * 9;
        for (int t = 0; t < 9; ++t) {
          V x[NU];
          for (int u = 0; u < NU; ++u) x[u] = loadu<V>(src + off[t] + at(u, in_stride));
          for (int j = 0; j < CB; ++j) {
            const T wj = wc[static_cast<std::size_t>(j) * cin * 9 + t];
            for (int u = 0; u < NU; ++u) acc[j][u] += wj * x[u];
          }
        }
      }
      for (int j = 0; j < CB; ++j) {
        T* dst = out + static_cast<std::size_t>(co0 + j) * ps + q;
        for (int u = 0; u < NU; ++u) {
          V a = acc[j][u];
          if (relu) a = a > V{} ? a : V{};
          a = inside[u % NV] != V{} ? a : V{};
          storeu(dst + at(u, out_stride), a);
        }
      }
    }
  }
  return q0 + L;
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

// Samples [0, S) of the layer: in (S, cin planes n) -> out (S, cout planes n).
template <class T>
void conv_dispatch(const T* in, int S, int cin, int cout, int n, const T* w, const T* b, T* out,
                   bool relu, Border border, const T* next = nullptr, std::size_t next_count = 0) {
  assert(cout % 8 == 0 || cout == 1);
  const std::size_t ps = plane_size(n), is = cin * ps, os = cout * ps;
  // Two samples a block where the span is an odd number of vectors (8x8 planes, 80 pixels),
  // which blocks of two vectors of one sample would round up. The paired samples' span ends
  // first; the others store zeros past it.
  constexpr int VL = Vec<T>::lanes;
  const bool pairs = round_up(interior_span(n), 2 * VL) > round_up(interior_span(n), VL);
  // `next` spread over the register blocks: 8 channels by two vectors of one sample, or by
  // one vector of each of two.
  Prefetch pf;
  if (next && cout % 8 == 0) {
    const std::size_t lines = next_count * sizeof(T) / 64 + 1;
    const int span = interior_span(n), one = round_up(span, 2 * VL) / (2 * VL),
              two = round_up(span, VL) / VL;
    const std::size_t blocks =
        std::size_t(pairs ? S / 2 * two + S % 2 * one : S * one) * std::size_t(cout / 8);
    pf = {reinterpret_cast<const char*>(next), reinterpret_cast<const char*>(next + next_count),
          static_cast<int>((lines + blocks - 1) / blocks) + 1};
  }
  Prefetch* p = next ? &pf : nullptr;
  int s = 0, end = plane_size(n);
  if (cout % 8 == 0 && pairs)
    for (; s + 2 <= S; s += 2)
      end = std::min(end, conv_core<T, 8, 1, 2>(in + s * is, cin, cout, n, w, b, out + s * os, relu,
                                                p, is, os));
  for (; s < S; ++s)
    end = std::min(end,
                   cout % 8 == 0
                       ? conv_core<T, 8, 2>(in + s * is, cin, cout, n, w, b, out + s * os, relu, p)
                       : conv_core_one<T, 4>(in + s * is, cin, n, w, b, out + s * os, relu));
  if (border == Border::Clear) zero_outside(out, S * cout, n, end);
}

}  // namespace

template <class T>
void zero_border(T* planes, int count, int n) {
  const int P = pitch(n), ps = plane_size(n);
  for (int c = 0; c < count; ++c) {
    T* p = planes + static_cast<std::size_t>(c) * ps;
    std::fill(p, p + P, T(0));
    for (int y = 1; y <= n; ++y) {
      p[y * P] = T(0);
      p[y * P + n + 1] = T(0);
    }
    std::fill(p + (n + 1) * P, p + ps, T(0));
  }
}

template <class T>
void pack_planes(const T* src, int count, int n, T* dst) {
  const int P = pitch(n), ps = plane_size(n);
  for (int c = 0; c < count; ++c) {
    T* p = dst + static_cast<std::size_t>(c) * ps;
    std::fill(p, p + ps, T(0));
    for (int y = 0; y < n; ++y)
      std::copy(src + (static_cast<std::size_t>(c) * n + y) * n,
                src + (static_cast<std::size_t>(c) * n + y) * n + n, p + (y + 1) * P + 1);
  }
}

template <class T>
void unpack_planes(const T* src, int count, int n, T* dst) {
  const int P = pitch(n), ps = plane_size(n);
  for (int c = 0; c < count; ++c) {
    const T* p = src + static_cast<std::size_t>(c) * ps;
    for (int y = 0; y < n; ++y)
      std::copy(p + (y + 1) * P + 1, p + (y + 1) * P + 1 + n,
                dst + (static_cast<std::size_t>(c) * n + y) * n);
  }
}

template <class T>
void conv3x3_forward(const T* in, int S, int cin, int cout, int n, const T* w, const T* b, T* out,
                     bool relu, Border border) {
  conv_dispatch(in, S, cin, cout, n, w, b, out, relu, border);
}

template <class T>
void conv3x3_backward_data(const T* gout, int S, int cin, int cout, int n, const T* w, T* gin,
                           T* wt, Border border, const T* next, std::size_t next_count) {
  // gin[ci][q] = sum_{co,t} w[co][ci][t] gout[co][q - off_t], and -off_t = off_{8-t}:
  // a forward convolution with the kernel transposed over channels and flipped.
  for (int co = 0; co < cout; ++co)
    for (int ci = 0; ci < cin; ++ci)
      for (int t = 0; t < 9; ++t)
        wt[(static_cast<std::size_t>(ci) * cout + co) * 9 + (8 - t)] =
            w[(static_cast<std::size_t>(co) * cin + ci) * 9 + t];
  conv_dispatch<T>(gout, S, cout, cin, n, wt, nullptr, gin, false, border, next, next_count);
}

namespace {
// sums[a] = the lanes of acc[a] summed in lane order from zero, the bits of the scalar loop,
// a vector's lanes of accumulators at a time: transposed, lane a of the vectors' sum is
// accumulator a's. (Scalar, the 18 sums of a weight-gradient block cost as much as the
// block's FMAs on 8x8 planes.)
template <class T, int N>
void lane_sums(const typename Vec<T>::type* acc, T* sums) {
  using V = typename Vec<T>::type;
  constexpr int VL = Vec<T>::lanes;
  int a = 0;
  for (; a + VL <= N; a += VL) {
    V r[VL];
    for (int l = 0; l < VL; ++l) r[l] = acc[a + l];
    simd::transpose(r);
    V sum = V{};
    for (int l = 0; l < VL; ++l) sum += r[l];
    storeu(sums + a, sum);
  }
  for (; a < N; ++a) {
    T sum = 0;
    for (int l = 0; l < VL; ++l) sum += acc[a][l];
    sums[a] = sum;
  }
}

// dw[co][ci][t] += sum_{s,q} gout[s][co][q] in[s][ci][q + off_t] for CB (1 or 2) output
// channels and all 9 taps: CB*9 vector accumulators, each of the three input rows loaded once
// per vector step (the next step's load supplies the shifted lanes).
template <class T, int CB>
void wgrad_rows(const T* gout, const T* in, int S, int cin, int cout, int n, int co0, T* dw,
                bool assign) {
  using V = typename Vec<T>::type;
  constexpr int VL = Vec<T>::lanes;
  const std::size_t ps = plane_size(n);
  const int P = pitch(n), q0 = interior_first(n);
  const int L = round_up(interior_span(n), VL);
  for (int ci = 0; ci < cin; ++ci) {
    V acc[CB][9];
    for (int j = 0; j < CB; ++j)
      for (int t = 0; t < 9; ++t) acc[j][t] = V{};
    for (int s = 0; s < S; ++s) {
      const T* x = in + (s * cin + ci) * ps + q0 - 1;  // dx = 0 column
      const T* g = gout + (s * cout + co0) * ps + q0;
      // The planes of the next sample (or of the next input channel's first), fetched while
      // this one is summed: the streams are too short for the hardware prefetcher.
      const int sn = s + 1 < S ? s + 1 : 0, cn = s + 1 < S ? ci : ci + 1;
      const T* xn = in + (sn * cin + std::min(cn, cin - 1)) * ps + q0 - 1 - P;
      const T* gn = gout + (sn * cout + co0) * ps + q0;
      V cur[3];
      for (int dy = 0; dy < 3; ++dy) cur[dy] = loadu<V>(x + (dy - 1) * P);
      for (int q = 0; q < L; q += VL) {
        __builtin_prefetch(xn + q);
        V gv[CB];
        for (int j = 0; j < CB; ++j) {
          __builtin_prefetch(gn + j * ps + q);
          gv[j] = loadu<V>(g + j * ps + q);
        }
#pragma GCC unroll 3
        for (int dy = 0; dy < 3; ++dy) {
          const V nxt = loadu<V>(x + (dy - 1) * P + q + VL);
          const V x0 = cur[dy], x1 = shifted<1>(cur[dy], nxt), x2 = shifted<2>(cur[dy], nxt);
          for (int j = 0; j < CB; ++j) acc[j][3 * dy] += gv[j] * x0;
          for (int j = 0; j < CB; ++j) acc[j][3 * dy + 1] += gv[j] * x1;
          for (int j = 0; j < CB; ++j) acc[j][3 * dy + 2] += gv[j] * x2;
          cur[dy] = nxt;
        }
      }
    }
    T sums[CB * 9];
    lane_sums<T, CB * 9>(&acc[0][0], sums);
    for (int j = 0; j < CB; ++j)
      for (int t = 0; t < 9; ++t) {
        T& d = dw[(static_cast<std::size_t>(co0 + j) * cin + ci) * 9 + t];
        d = (assign ? T(0) : d) + sums[j * 9 + t];
      }
  }
}
}  // namespace

template <class T>
void conv3x3_backward_weights(const T* gout, const T* in, int S, int cin, int cout, int n, T* dw,
                              T* db, bool assign) {
  using V = typename Vec<T>::type;
  constexpr int VL = Vec<T>::lanes;
  const std::size_t ps = plane_size(n);
  int co0 = 0;
  for (; co0 + 2 <= cout; co0 += 2) wgrad_rows<T, 2>(gout, in, S, cin, cout, n, co0, dw, assign);
  for (; co0 < cout; ++co0) wgrad_rows<T, 1>(gout, in, S, cin, cout, n, co0, dw, assign);
  const int q0 = interior_first(n), L = round_up(interior_span(n), VL);
  for (int co = 0; co < cout; ++co) {
    V acc = V{};
    for (int s = 0; s < S; ++s) {
      const T* g = gout + (s * cout + co) * ps + q0;
      for (int q = 0; q < L; q += VL) acc += loadu<V>(g + q);
    }
    T sum = 0;
    for (int l = 0; l < VL; ++l) sum += acc[l];
    db[co] = (assign ? T(0) : db[co]) + sum;
  }
}

template <class T>
void relu_dropout_backward(T* g, const T* y, std::size_t count, T scale) {
  for (std::size_t i = 0; i < count; ++i) g[i] = y[i] > T(0) ? g[i] * scale : T(0);
}

template <class T>
void leaky_relu_forward(T* y, std::size_t count, T slope) {
  for (std::size_t i = 0; i < count; ++i) y[i] = y[i] > T(0) ? y[i] : slope * y[i];
}

template <class T>
void leaky_relu_backward(T* g, const T* y, std::size_t count, T slope) {
  for (std::size_t i = 0; i < count; ++i) g[i] = y[i] > T(0) ? g[i] : slope * g[i];
}

std::uint32_t dropout_threshold(double p) {
  assert(p >= 0 && p < 1);
  return static_cast<std::uint32_t>(
      std::llround(p * 4294967296.0 > 4294967295.0 ? 4294967295.0 : p * 4294967296.0));
}

template <class T>
void dropout_mask(std::uint64_t key, int count, std::uint32_t thr, T scale, T* m) {
  for (int e = 0; e < count; ++e)
    m[e] = static_cast<std::uint32_t>(mix64(key + static_cast<std::uint64_t>(e)) >> 32) >= thr
               ? scale
               : T(0);
}

namespace {
using U64x8 = std::uint64_t __attribute__((vector_size(64)));

// v * scale where (h >> 32) >= thr, else 0, lane by lane: h holds the hashes of 8 elements.
// (h >> 32) >= thr exactly when h >= thr * 2^32, one unsigned compare into a mask register.
template <class T>
inline typename simd::VecN<T, 8>::type kept(const U64x8& h, std::uint32_t thr,
                                            const typename simd::VecN<T, 8>::type& v, T scale) {
  using V = typename simd::VecN<T, 8>::type;
#ifdef __AVX512F__
  if constexpr (sizeof(T) == 4) {
    const __mmask8 keep = _mm512_cmpge_epu64_mask(
        reinterpret_cast<__m512i>(h),
        _mm512_set1_epi64(static_cast<long long>(static_cast<std::uint64_t>(thr) << 32)));
    return reinterpret_cast<V>(
        _mm256_maskz_mul_ps(keep, reinterpret_cast<__m256>(v), _mm256_set1_ps(scale)));
  }
#endif
  using M = std::conditional_t<sizeof(T) == 4, std::int32_t __attribute__((vector_size(32))),
                               std::int64_t __attribute__((vector_size(64)))>;
  using U32 = std::uint32_t __attribute__((vector_size(32)));
  const M keep = __builtin_convertvector(__builtin_convertvector(h >> 32, U32) >= thr, M);
  return keep ? v * scale : V{};
}

// x[e] <- src[e] * scale where (mix64(base + e) >> 32) >= thr, else 0, for e in [0, count)
// (src may be x): the hash in 8 lanes of 64 bits at a time (integer arithmetic: the same bits
// as the scalar loop).
template <class T>
void dropout_span(const T* src, T* x, int count, std::uint64_t base, std::uint32_t thr, T scale) {
  using V = typename simd::VecN<T, 8>::type;
  int e = 0;
  for (; e + 8 <= count; e += 8) {
    const U64x8 h =
        mix64_lanes(base + static_cast<std::uint64_t>(e) + U64x8{0, 1, 2, 3, 4, 5, 6, 7});
    storeu(x + e, kept(h, thr, loadu<V>(src + e), scale));
  }
  for (; e < count; ++e) {
    const bool keep =
        static_cast<std::uint32_t>(mix64(base + static_cast<std::uint64_t>(e)) >> 32) >= thr;
    x[e] = keep ? src[e] * scale : T(0);
  }
}

// dropout_span over the N rows of a plane's interior (row y at y * pitch, elements base +
// y * N + x), N a multiple of 8: the whole plane in one loop of known length, which matters
// on 8x8 planes, where a row is a single vector.
template <class T, int N>
void dropout_plane(const T* src, T* x, std::uint64_t base, std::uint32_t thr, T scale) {
  using V = typename simd::VecN<T, 8>::type;
  for (int y = 0; y < N; ++y)
    for (int e = 0; e < N; e += 8) {
      const int at = y * pitch(N) + e;
      const U64x8 h =
          mix64_lanes(base + static_cast<std::uint64_t>(y * N + e) + U64x8{0, 1, 2, 3, 4, 5, 6, 7});
      storeu(x + at, kept(h, thr, loadu<V>(src + at), scale));
    }
}
}  // namespace

template <class T>
void dropout_planes(T* x, int S, int C, int n, const std::uint64_t* keys, std::uint32_t thr,
                    T scale, const T* src) {
  const int P = pitch(n);
  const std::size_t ps = plane_size(n);
  for (int s = 0; s < S; ++s)
    for (int c = 0; c < C; ++c) {
      const std::size_t at = (static_cast<std::size_t>(s) * C + c) * ps + P + 1;
      const std::uint64_t base = keys[s] + static_cast<std::uint64_t>(c * n * n);
      const T* from = src ? src + at : x + at;
      const bool known = simd::with_value<8, 16, 32>(n, [&](auto side) {
        dropout_plane<T, decltype(side)::value>(from, x + at, base, thr, scale);
      });
      if (!known)
        for (int y = 0; y < n; ++y)
          dropout_span(from + y * P, x + at + y * P, n, base + static_cast<std::uint64_t>(y * n),
                       thr, scale);
    }
}

template <class T>
void dropout_rows(T* x, int S, int len, int ld, const std::uint64_t* keys, std::uint32_t thr,
                  T scale) {
  for (int s = 0; s < S; ++s)
    dropout_span(x + static_cast<std::size_t>(s) * ld, x + static_cast<std::size_t>(s) * ld, len,
                 keys[s], thr, scale);
}

template <class T>
void softmax_sigmoid_forward(const T* a, int S, T* s, T* w) {
  for (int i = 0; i < S; ++i) {
    T e[3], sum = 0;
    for (int k = 0; k < 3; ++k) s[3 * i + k] = T(1) / (T(1) + std::exp(-a[3 * i + k]));
    // s is in (0, 1): exp cannot overflow, no max-shift needed.
    for (int k = 0; k < 3; ++k) sum += (e[k] = std::exp(s[3 * i + k]));
    for (int k = 0; k < 3; ++k) w[3 * i + k] = e[k] / sum;
  }
}

template <class T>
void softmax_sigmoid_backward(const T* dw, const T* s, const T* w, int S, T* da) {
  for (int i = 0; i < S; ++i) {
    T dot = 0;
    for (int k = 0; k < 3; ++k) dot += w[3 * i + k] * dw[3 * i + k];
    for (int k = 0; k < 3; ++k) {
      const T ds = w[3 * i + k] * (dw[3 * i + k] - dot);
      const T sk = s[3 * i + k];
      da[3 * i + k] = ds * sk * (T(1) - sk);
    }
  }
}

// Not inlined: inside a caller's expression GCC would contract its products with the
// caller's sums (FMA), and the step's bytes would depend on where it is called from.
template <class T>
[[gnu::noinline]] T reg_target(T x) {
  return T(1) / (T(1) + std::exp(-std::exp(-x * x)));
}
template <class T>
[[gnu::noinline]] T reg_target_deriv(T x) {
  const T e = std::exp(-x * x);
  const T s = T(1) / (T(1) + std::exp(-e));
  return s * (T(1) - s) * e * (T(-2) * x);
}

template <class T>
void regulariser_ascoded_forward(const T* w, int B, T beta, T* out) {
  // The per-sample terms are stored before they are summed, so no FMA fuses a term with
  // the running sum: the bytes do not depend on how the compiler contracts the loop.
  for (int i = 0; i < 3 * B; ++i) {
    const T r = w[i] - reg_target(w[i]);
    out[i] = beta * r * r;
  }
  for (int k = 0; k < 3; ++k) {
    T sum = 0;
    for (int b = 0; b < B; ++b) sum += out[3 * b + k];
    for (int b = 0; b < B; ++b) out[3 * b + k] = w[3 * b + k] - sum / T(B);
  }
}
template <class T>
void regulariser_ascoded_backward(const T* w, const T* dout, int B, T beta, T* dw) {
  for (int k = 0; k < 3; ++k) {
    T sum = 0;
    for (int b = 0; b < B; ++b) sum += dout[3 * b + k];
    for (int b = 0; b < B; ++b) {
      const T x = w[3 * b + k];
      dw[3 * b + k] = dout[3 * b + k] -
                      sum / T(B) * T(2) * beta * (x - reg_target(x)) * (T(1) - reg_target_deriv(x));
    }
  }
}
template <class T>
void regulariser_paper_forward(const T* w, const T* l, int B, T beta, T* out) {
  for (int i = 0; i < 3 * B; ++i) out[i] = w[i] - beta * (w[i] - reg_target(l[i]));
}
template <class T>
void regulariser_paper_backward(const T* dout, int B, T beta, T* dw) {
  for (int i = 0; i < 3 * B; ++i) dw[i] = (T(1) - beta) * dout[i];
}

#define EFFERENCE_NN_INSTANTIATE(T)                                                                \
  template void zero_border<T>(T*, int, int);                                                      \
  template void pack_planes<T>(const T*, int, int, T*);                                            \
  template void unpack_planes<T>(const T*, int, int, T*);                                          \
  template void conv3x3_forward<T>(const T*, int, int, int, int, const T*, const T*, T*, bool,     \
                                   Border);                                                        \
  template void leaky_relu_forward<T>(T*, std::size_t, T);                                         \
  template void leaky_relu_backward<T>(T*, const T*, std::size_t, T);                              \
  template void conv3x3_backward_data<T>(const T*, int, int, int, int, const T*, T*, T*, Border,   \
                                         const T*, std::size_t);                                   \
  template void conv3x3_backward_weights<T>(const T*, const T*, int, int, int, int, T*, T*, bool); \
  template void relu_dropout_backward<T>(T*, const T*, std::size_t, T);                            \
  template void dropout_planes<T>(T*, int, int, int, const std::uint64_t*, std::uint32_t, T,       \
                                  const T*);                                                       \
  template void dropout_rows<T>(T*, int, int, int, const std::uint64_t*, std::uint32_t, T);        \
  template void dropout_mask<T>(std::uint64_t, int, std::uint32_t, T, T*);                         \
  template void softmax_sigmoid_forward<T>(const T*, int, T*, T*);                                 \
  template void softmax_sigmoid_backward<T>(const T*, const T*, const T*, int, T*);                \
  template T reg_target<T>(T);                                                                     \
  template T reg_target_deriv<T>(T);                                                               \
  template void regulariser_ascoded_forward<T>(const T*, int, T, T*);                              \
  template void regulariser_ascoded_backward<T>(const T*, const T*, int, T, T*);                   \
  template void regulariser_paper_forward<T>(const T*, const T*, int, T, T*);                      \
  template void regulariser_paper_backward<T>(const T*, int, T, T*);

EFFERENCE_NN_INSTANTIATE(float)
EFFERENCE_NN_INSTANTIATE(double)

}  // namespace efference::nn
