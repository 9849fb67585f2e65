#pragma once
// GCC vector extensions shared by the hand-vectorised kernels: one 64-byte register of T
// (split into narrower ones by the compiler when the ISA has no 512-bit vectors). Keeps
// accumulators in registers where plain arrays would spill.
#include <cstring>

namespace efference::nn::simd {

template <class T>
struct Vec {
  typedef T type __attribute__((vector_size(64)));
  static constexpr int lanes = 64 / static_cast<int>(sizeof(T));
};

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

}  // namespace efference::nn::simd
