#pragma once
// GCC vector extensions shared by the hand-vectorised kernels: one 64-byte register of T
// (split into narrower ones by the compiler when the ISA has no 512-bit vectors). Keeps
// accumulators in registers where plain arrays would spill.
#include <cstring>
#include <type_traits>
#include <utility>

namespace efference::nn::simd {

// N lanes of T (the pooling kernels' rows: a row of 2N inputs is split into its even and odd
// columns, which are the 2x2 windows' left and right halves).
template <class T, int N>
struct VecN {
  typedef T type __attribute__((vector_size(N * sizeof(T))));
};

// One 64-byte register of T: the kernels' accumulators.
template <class T>
struct Vec {
  static constexpr int lanes = 64 / static_cast<int>(sizeof(T));
  using type = typename VecN<T, lanes>::type;
};

// concat(a, b)[K .. K + lanes): a row shifted by K pixels (valignd), so that a row is loaded
// once and its dx offsets are formed in registers.
template <int K>
inline Vec<float>::type shifted(const Vec<float>::type& a, const Vec<float>::type& b) {
#ifdef __AVX512F__
  // GCC makes the shuffle below a vpermt2ps, which overwrites a source and has a longer
  // latency. Given the intrinsic, it loaded the row twice, once per vector type, in the
  // weight gradient's loop; the instruction itself keeps it in one register.
  Vec<float>::type r;
  asm("valignd %3, %1, %2, %0" : "=v"(r) : "v"(a), "v"(b), "i"(K));
  return r;
#else
  return __builtin_shufflevector(a, b, K, K + 1, K + 2, K + 3, K + 4, K + 5, K + 6, K + 7, K + 8,
                                 K + 9, K + 10, K + 11, K + 12, K + 13, K + 14, K + 15);
#endif
}
template <int K>
inline Vec<double>::type shifted(const Vec<double>::type& a, const Vec<double>::type& b) {
  return __builtin_shufflevector(a, b, K, K + 1, K + 2, K + 3, K + 4, K + 5, K + 6, K + 7);
}

template <class V, class T>
inline V loadu(const T* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class V, class T>
inline void storeu(T* p, const V& v) {
  std::memcpy(p, &v, sizeof v);
}

template <std::size_t F, class V, std::size_t... I>
inline V every_other(const V& a, const V& b, std::index_sequence<I...>) {
  return __builtin_shufflevector(a, b, (2 * I + F)...);
}
// Lanes F, F + 2, F + 4, ... of the 2N lanes a, b: the even (F = 0) or odd (F = 1) ones.
template <int N, std::size_t F, class V>
inline V even_odd(const V& a, const V& b) {
  return every_other<F>(a, b, std::make_index_sequence<N>{});
}

template <class V, std::size_t H, std::size_t... I>
inline V interleave_half(const V& e, const V& o, std::index_sequence<I...>) {
  constexpr std::size_t N = sizeof...(I);
  return __builtin_shufflevector(e, o, ((I % 2 == 0 ? 0 : N) + H * N / 2 + I / 2)...);
}
// The inverse of even_odd: e0 o0 e1 o1 ... as two vectors, the first half (h = 0) or the
// second (h = 1).
template <int N, std::size_t H, class V>
inline V interleave(const V& e, const V& o) {
  return interleave_half<V, H>(e, o, std::make_index_sequence<N>{});
}

// f(std::integral_constant<int, R>{}) for a run-time R in [1, N]: a kernel's row count as a
// template argument, so its accumulators are registers.
template <int N, class F>
inline void with_count(int R, F&& f) {
  if constexpr (N >= 1) {
    if (R == N) return f(std::integral_constant<int, N>{});
    with_count<N - 1>(R, f);
  }
}

// f(std::integral_constant<int, V>{}) for the V of Vs equal to a run-time v (a plane's side
// as a template argument); whether there was one.
template <int... Vs, class F>
inline bool with_value(int v, F&& f) {
  return ((v == Vs ? (f(std::integral_constant<int, Vs>{}), true) : false) || ...);
}

// One stage of a VL x VL transpose in registers: rows i and i + K swap their off-diagonal
// K x K blocks (concat(a, b) indices).
template <int K, class V, std::size_t... J>
inline V stage_low(V a, V b, std::index_sequence<J...>) {
  return __builtin_shufflevector(a, b, ((J & K) ? int(sizeof...(J) + J - K) : int(J))...);
}
template <int K, class V, std::size_t... J>
inline V stage_high(V a, V b, std::index_sequence<J...>) {
  return __builtin_shufflevector(a, b, ((J & K) ? int(sizeof...(J) + J) : int(J + K))...);
}
template <int K, class V, int VL>
inline void transpose_stages(V (&r)[VL]) {
  if constexpr (K < VL) {
    for (int i = 0; i < VL; ++i)
      if (!(i & K)) {
        const V a = r[i], b = r[i + K];
        r[i] = stage_low<K>(a, b, std::make_index_sequence<VL>{});
        r[i + K] = stage_high<K>(a, b, std::make_index_sequence<VL>{});
      }
    transpose_stages<2 * K, V, VL>(r);
  }
}
// r, VL vectors of VL lanes, transposed in place: afterwards r[i][j] is the old r[j][i].
template <class V, int VL>
inline void transpose(V (&r)[VL]) {
  transpose_stages<1, V, VL>(r);
}

}  // namespace efference::nn::simd
