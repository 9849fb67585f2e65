#include "nn/kernels.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#ifdef __AVX512F__
#include <immintrin.h>
#endif
#include <type_traits>

#include "core/rng.hpp"
#include "nn/simd.hpp"

namespace efference::nn {
namespace {

using simd::loadu;
using simd::storeu;
using simd::Vec;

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

#define EFFERENCE_NN_INSTANTIATE(T)                                                          \
  template void zero_border<T>(T*, int, int);                                                \
  template void pack_planes<T>(const T*, int, int, T*);                                      \
  template void unpack_planes<T>(const T*, int, int, T*);                                    \
  template void leaky_relu_forward<T>(T*, std::size_t, T);                                   \
  template void leaky_relu_backward<T>(T*, const T*, std::size_t, T);                        \
  template void relu_dropout_backward<T>(T*, const T*, std::size_t, T);                      \
  template void dropout_planes<T>(T*, int, int, int, const std::uint64_t*, std::uint32_t, T, \
                                  const T*);                                                 \
  template void dropout_rows<T>(T*, int, int, int, const std::uint64_t*, std::uint32_t, T);  \
  template void dropout_mask<T>(std::uint64_t, int, std::uint32_t, T, T*);                   \
  template void softmax_sigmoid_forward<T>(const T*, int, T*, T*);                           \
  template void softmax_sigmoid_backward<T>(const T*, const T*, const T*, int, T*);          \
  template T reg_target<T>(T);                                                               \
  template T reg_target_deriv<T>(T);                                                         \
  template void regulariser_ascoded_forward<T>(const T*, int, T, T*);                        \
  template void regulariser_ascoded_backward<T>(const T*, const T*, int, T, T*);             \
  template void regulariser_paper_forward<T>(const T*, const T*, int, T, T*);                \
  template void regulariser_paper_backward<T>(const T*, int, T, T*);

EFFERENCE_NN_INSTANTIATE(float)
EFFERENCE_NN_INSTANTIATE(double)

}  // namespace efference::nn
