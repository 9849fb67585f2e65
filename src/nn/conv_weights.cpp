// The 3x3 convolution's weight and bias gradients on padded planes.
#include <algorithm>
#include <cstddef>

#include "nn/kernels.hpp"
#include "nn/simd.hpp"

namespace efference::nn {
namespace {
using namespace simd;  // Vec, loadu, storeu, shifted, transpose
}  // namespace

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

#define EFFERENCE_NN_CONV_WEIGHTS(T) \
  template void conv3x3_backward_weights<T>(const T*, const T*, int, int, int, int, T*, T*, bool);

EFFERENCE_NN_CONV_WEIGHTS(float)
EFFERENCE_NN_CONV_WEIGHTS(double)

}  // namespace efference::nn
