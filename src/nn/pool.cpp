// The 2x2 pooling and nearest upsampling kernels on padded planes (kernels.hpp), vectorised
// over a row's windows: the even and odd columns of two input rows are a window group's four
// corners.
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <type_traits>

#include "nn/kernels.hpp"
#include "nn/simd.hpp"

namespace efference::nn {
namespace {

using simd::even_odd;
using simd::interleave;
using simd::loadu;
using simd::storeu;
using simd::VecN;

// std::max's choice lane by lane (b where a < b, else a), so the vector kernels give the
// scalar ones' bits, NaNs included.
template <class V>
inline V vmax(const V& a, const V& b) {
  return a < b ? b : a;
}

// M adjacent 2x2 windows: r0, r1 point at 2M values of two input rows.
template <class T, int M>
struct Windows {
  using V = typename VecN<T, M>::type;
  V v0, v1, v2, v3;  // the windows' (0,0), (0,1), (1,0), (1,1)
  Windows(const T* r0, const T* r1) {
    const V a = loadu<V>(r0), b = loadu<V>(r0 + M), c = loadu<V>(r1), d = loadu<V>(r1 + M);
    v0 = even_odd<M, 0>(a, b);
    v1 = even_odd<M, 1>(a, b);
    v2 = even_odd<M, 0>(c, d);
    v3 = even_odd<M, 1>(c, d);
  }
  V max() const { return vmax(vmax(v0, v1), vmax(v2, v3)); }
};

// 2M values e0 o0 e1 o1 ... to p.
template <int M, class T, class V>
inline void store_interleaved(T* p, const V& e, const V& o) {
  storeu(p, interleave<M, 0>(e, o));
  storeu(p + M, interleave<M, 1>(e, o));
}

// Windows of one output row, M at a time (the vector width that divides the row), else one
// at a time: f(M-tag, x) for the first window x of each group.
template <class F>
void by_window_groups(int m, F&& f) {
  int x = 0;
  if (m % 16 == 0)
    for (; x < m; x += 16) f(std::integral_constant<int, 16>{}, x);
  else if (m % 8 == 0)
    for (; x < m; x += 8) f(std::integral_constant<int, 8>{}, x);
  else if (m % 4 == 0)
    for (; x < m; x += 4) f(std::integral_constant<int, 4>{}, x);
  for (; x < m; ++x) f(std::integral_constant<int, 1>{}, x);
}

// Rows of m = 4, 8 or 16 windows, R = 16 / m rows to a group of 16 lanes (one vector of
// float), lane r m + x being window x of the group's row r: a row of 4 or 8 alone fills a
// quarter or half of a vector. The lanes see the operations of one row's group, so the same
// bits; the sides are constants, so the loops are short and known.
template <int m>
inline constexpr int kStack = 16 / m;

template <class V, std::size_t... I>
inline auto concat_lanes(const V& lo, const V& hi, std::index_sequence<I...>) {
  return __builtin_shufflevector(lo, hi, I...);
}
// K runs of W values, run k at p + k * stride, as one vector of K W lanes.
template <class T, int W, int K>
inline typename VecN<T, W * K>::type load_runs(const T* p, std::ptrdiff_t stride) {
  if constexpr (K == 1) {
    return loadu<typename VecN<T, W>::type>(p);
  } else {
    return concat_lanes(load_runs<T, W, K / 2>(p, stride),
                        load_runs<T, W, K / 2>(p + K / 2 * stride, stride),
                        std::make_index_sequence<W * K>{});
  }
}
// The inverse: lanes [k W, (k + 1) W) to p + k * stride.
template <class T, int W, int K, class V>
inline void store_runs(T* p, std::ptrdiff_t stride, const V& v) {
  const T* lanes = reinterpret_cast<const T*>(&v);
  for (int k = 0; k < K; ++k) std::memcpy(p + k * stride, lanes + k * W, W * sizeof(T));
}

// Half h of the 32 values that R rows of m windows take from their top (or bottom) input
// rows, row after row: rows 2 pitch apart from `row`.
template <class T, int m, int h>
inline typename VecN<T, 16>::type stacked_half(const T* row, int pitch) {
  constexpr int R = kStack<m>;
  if constexpr (R == 1)
    return loadu<typename VecN<T, 16>::type>(row + 16 * h);
  else
    return load_runs<T, 2 * m, R / 2>(row + h * R * pitch, 2 * pitch);
}
// Its inverse: the 16 values v to half h.
template <class T, int m, int h, class V>
inline void store_stacked_half(T* row, int pitch, const V& v) {
  constexpr int R = kStack<m>;
  if constexpr (R == 1)
    storeu(row + 16 * h, v);
  else
    store_runs<T, 2 * m, R / 2>(row + h * R * pitch, 2 * pitch, v);
}

// The four corners of R rows of m windows from row y on, a plane's input rows `pitch` apart
// (top: the first interior pixel of the first window row's top input row).
template <class T, int m>
struct StackedWindows {
  using V = typename VecN<T, 16>::type;
  V v0, v1, v2, v3;
  StackedWindows(const T* top, int pitch) {
    // A window row's two input rows are 2 m values each; a vector's 32 values (a, b) are
    // the R rows' in order, so even_odd splits them into the windows' columns.
    const V a = stacked_half<T, m, 0>(top, pitch), b = stacked_half<T, m, 1>(top, pitch),
            c = stacked_half<T, m, 0>(top + pitch, pitch),
            d = stacked_half<T, m, 1>(top + pitch, pitch);
    v0 = even_odd<16, 0>(a, b);
    v1 = even_odd<16, 1>(a, b);
    v2 = even_odd<16, 0>(c, d);
    v3 = even_odd<16, 1>(c, d);
  }
  V max() const { return vmax(vmax(v0, v1), vmax(v2, v3)); }
};

// gout routed to the first maximum of each window in the order (0,0), (0,1), (1,0), (1,1);
// with Relu, then g <- v > 0 ? g * scale : 0 (relu_dropout_backward on the window's inputs).
template <class T, int M, bool Relu>
inline void pool_backward_group(const T* r0, const T* r1, const T* g, T* d0, T* d1, T scale) {
  if constexpr (M == 1) {
    const T v0 = r0[0], v1 = r0[1], v2 = r1[0], v3 = r1[1];
    const T mx = std::max(std::max(v0, v1), std::max(v2, v3));
    T rem = g[0];
    T a = v0 == mx ? rem : T(0);
    rem = v0 == mx ? T(0) : rem;
    T b = v1 == mx ? rem : T(0);
    rem = v1 == mx ? T(0) : rem;
    T c = v2 == mx ? rem : T(0);
    rem = v2 == mx ? T(0) : rem;
    T d = rem;
    if constexpr (Relu) {
      a = v0 > T(0) ? a * scale : T(0);
      b = v1 > T(0) ? b * scale : T(0);
      c = v2 > T(0) ? c * scale : T(0);
      d = v3 > T(0) ? d * scale : T(0);
    }
    d0[0] = a;
    d0[1] = b;
    d1[0] = c;
    d1[1] = d;
  } else {
    using V = typename VecN<T, M>::type;
    const Windows<T, M> w(r0, r1);
    const V mx = w.max(), z = V{};
    V rem = loadu<V>(g);
    V a = w.v0 == mx ? rem : z;
    rem = w.v0 == mx ? z : rem;
    V b = w.v1 == mx ? rem : z;
    rem = w.v1 == mx ? z : rem;
    V c = w.v2 == mx ? rem : z;
    rem = w.v2 == mx ? z : rem;
    V d = rem;
    if constexpr (Relu) {
      a = w.v0 > z ? a * scale : z;
      b = w.v1 > z ? b * scale : z;
      c = w.v2 > z ? c * scale : z;
      d = w.v3 > z ? d * scale : z;
    }
    store_interleaved<M>(d0, a, b);
    store_interleaved<M>(d1, c, d);
  }
}

template <class T, bool Relu>
void maxpool2_backward_impl(const T* gout, const T* in, int S, int C, int n, T* gin, T scale) {
  // The argmax is recomputed from the inputs: the stored output may be scaled by dropout.
  // Windows tile the interior, so every interior element is written once.
  const int m = n / 2, P = pitch(n), Q = pitch(m);
  const std::size_t pi = plane_size(n), po = plane_size(m);
  for (int sc = 0; sc < S * C; ++sc) {
    const T* a = in + sc * pi;
    const T* g = gout + sc * po;
    T* d = gin + sc * pi;
    for (int y = 0; y < m; ++y) {
      const int i0 = (2 * y + 1) * P + 1, i1 = i0 + P, o = (y + 1) * Q + 1;
      by_window_groups(m, [&](auto tag, int x) {
        pool_backward_group<T, decltype(tag)::value, Relu>(
            a + i0 + 2 * x, a + i1 + 2 * x, g + o + x, d + i0 + 2 * x, d + i1 + 2 * x, scale);
      });
    }
  }
  zero_border(gin, S * C, n);
}
// Each 2x2 window of the planes `big` (side 2m) reduced to one pixel of `small` (side m) by
// f(v00, v01, v10, v11), on scalars or lane by lane on vectors of M windows.
template <class T, class F>
void reduce_windows(const T* big, int count, int m, T* small, F&& f) {
  const int P = pitch(2 * m), Q = pitch(m);
  const std::size_t pb = plane_size(2 * m), psm = plane_size(m);
  for (int c = 0; c < count; ++c) {
    const T* a = big + c * pb;
    T* o = small + c * psm;
    for (int y = 0; y < m; ++y) {
      const T* r0 = a + (2 * y + 1) * P + 1;
      T* orow = o + (y + 1) * Q + 1;
      by_window_groups(m, [&](auto tag, int x) {
        constexpr int M = decltype(tag)::value;
        const T* w0 = r0 + 2 * x;
        if constexpr (M == 1) {
          orow[x] = f(w0[0], w0[1], w0[P], w0[P + 1]);
        } else {
          const Windows<T, M> w(w0, w0 + P);
          storeu(orow + x, f(w.v0, w.v1, w.v2, w.v3));
        }
      });
    }
  }
  zero_border(small, count, m);
}

// The window code of maxpool2_forward_code: where the first maximum is, as pool_backward_group
// finds it (the first lane equal to the max, else the last), and whether that input is > 0;
// lane by lane on vectors of windows, or on one window's scalars.
template <class V>
requires(!std::is_floating_point_v<V>) inline auto window_code(const V& v0, const V& v1,
                                                               const V& v2, const V& v3,
                                                               const V& mx) {
  using I = decltype(v0 == mx);
  const I e0 = v0 == mx, e1 = v1 == mx, e2 = v2 == mx;
  const I pos = e0 ? I{} : e1 ? I{} + 1 : e2 ? I{} + 2 : I{} + 3;
  const V at = e0 ? v0 : e1 ? v1 : e2 ? v2 : v3;
  return pos | ((at > V{}) & (I{} + kPoolCodePositive));
}
template <class T>
requires std::is_floating_point_v<T>
inline int window_code(T v0, T v1, T v2, T v3, T mx) {
  const int pos = v0 == mx ? 0 : v1 == mx ? 1 : v2 == mx ? 2 : 3;
  const T at = pos == 0 ? v0 : pos == 1 ? v1 : pos == 2 ? v2 : v3;
  return pos | (at > 0 ? kPoolCodePositive : 0);
}
}  // namespace

// maxpool2_forward_code on sides whose rows of windows are stacked (StackedWindows).
template <class T, int m>
void forward_code_stacked(const T* in, int planes, T* out, std::uint8_t* code) {
  constexpr int R = kStack<m>, P = pitch(2 * m), Q = pitch(m);
  constexpr std::size_t pb = plane_size(2 * m), psm = plane_size(m);
  for (int c = 0; c < planes; ++c)
    for (int y = 0; y < m; y += R) {
      const StackedWindows<T, m> w(in + c * pb + (2 * y + 1) * P + 1, P);
      const auto mx = w.max();
      store_runs<T, m, R>(out + c * psm + (y + 1) * Q + 1, Q, mx);
      const auto kv = window_code(w.v0, w.v1, w.v2, w.v3, mx);
      storeu(code + static_cast<std::size_t>(c) * m * m + y * m,
             __builtin_convertvector(kv, typename VecN<std::uint8_t, 16>::type));
    }
}

template <class T>
void maxpool2_forward_code(const T* in, int S, int C, int n, T* out, std::uint8_t* code,
                           Border border) {
  const int m = n / 2, P = pitch(n), Q = pitch(m);
  const std::size_t pb = plane_size(n), psm = plane_size(m);
  if (simd::with_value<16, 8, 4>(m, [&](auto side) {
        forward_code_stacked<T, decltype(side)::value>(in, S * C, out, code);
      })) {
    if (border == Border::Clear) zero_border(out, S * C, m);
    return;
  }
  for (int c = 0; c < S * C; ++c) {
    const T* a = in + c * pb;
    T* o = out + c * psm;
    std::uint8_t* k = code + static_cast<std::size_t>(c) * m * m;
    for (int y = 0; y < m; ++y) {
      const T* r0 = a + (2 * y + 1) * P + 1;
      T* orow = o + (y + 1) * Q + 1;
      std::uint8_t* krow = k + y * m;
      by_window_groups(m, [&](auto tag, int x) {
        constexpr int M = decltype(tag)::value;
        const T* w0 = r0 + 2 * x;
        if constexpr (M == 1) {
          const T v0 = w0[0], v1 = w0[1], v2 = w0[P], v3 = w0[P + 1];
          const T mx = vmax(vmax(v0, v1), vmax(v2, v3));
          orow[x] = mx;
          krow[x] = static_cast<std::uint8_t>(window_code(v0, v1, v2, v3, mx));
        } else {
          const Windows<T, M> w(w0, w0 + P);
          const auto mx = w.max();
          storeu(orow + x, mx);
          const auto kv = window_code(w.v0, w.v1, w.v2, w.v3, mx);
          storeu(krow + x, __builtin_convertvector(kv, typename VecN<std::uint8_t, M>::type));
        }
      });
    }
  }
  if (border == Border::Clear) zero_border(out, S * C, m);
}

// maxpool2_code_backward's interior on sides whose rows of windows are stacked.
template <class T, int m>
void code_backward_stacked(const T* gout, const std::uint8_t* code, int planes, T* gin, T scale) {
  constexpr int R = kStack<m>, P = pitch(2 * m), Q = pitch(m);
  constexpr std::size_t pi = plane_size(2 * m), po = plane_size(m);
  using V = typename VecN<T, 16>::type;
  using I = decltype(V{} == V{});
  using B = typename VecN<std::uint8_t, 16>::type;
  for (int sc = 0; sc < planes; ++sc)
    for (int y = 0; y < m; y += R) {
      const I kx =
          __builtin_convertvector(loadu<B>(code + static_cast<std::size_t>(sc) * m * m + y * m), I);
      const V z = V{}, gs = load_runs<T, m, R>(gout + sc * po + (y + 1) * Q + 1, Q) * scale;
      const I on = (kx & kPoolCodePositive) != 0, pos = kx & 3;
      T* top = gin + sc * pi + (2 * y + 1) * P + 1;
      const V a = (on & (pos == 0)) ? gs : z, b = (on & (pos == 1)) ? gs : z,
              c = (on & (pos == 2)) ? gs : z, d = (on & (pos == 3)) ? gs : z;
      store_stacked_half<T, m, 0>(top, P, simd::interleave<16, 0>(a, b));
      store_stacked_half<T, m, 1>(top, P, simd::interleave<16, 1>(a, b));
      store_stacked_half<T, m, 0>(top + P, P, simd::interleave<16, 0>(c, d));
      store_stacked_half<T, m, 1>(top + P, P, simd::interleave<16, 1>(c, d));
    }
}

template <class T>
void maxpool2_code_backward(const T* gout, const std::uint8_t* code, int S, int C, int n, T* gin,
                            T scale) {
  const int m = n / 2, P = pitch(n), Q = pitch(m);
  const std::size_t pi = plane_size(n), po = plane_size(m);
  if (simd::with_value<16, 8, 4>(m, [&](auto side) {
        code_backward_stacked<T, decltype(side)::value>(gout, code, S * C, gin, scale);
      })) {
    zero_border(gin, S * C, n);
    return;
  }
  for (int sc = 0; sc < S * C; ++sc) {
    const T* g = gout + sc * po;
    const std::uint8_t* k = code + static_cast<std::size_t>(sc) * m * m;
    T* d = gin + sc * pi;
    for (int y = 0; y < m; ++y) {
      const int i0 = (2 * y + 1) * P + 1, i1 = i0 + P, o = (y + 1) * Q + 1;
      by_window_groups(m, [&](auto tag, int x) {
        constexpr int M = decltype(tag)::value;
        T* d0 = d + i0 + 2 * x;
        T* d1 = d + i1 + 2 * x;
        if constexpr (M == 1) {
          const int kx = k[y * m + x];
          const T gs = kx & kPoolCodePositive ? g[o + x] * scale : T(0);
          const int pos = kx & 3;
          d0[0] = pos == 0 ? gs : T(0);
          d0[1] = pos == 1 ? gs : T(0);
          d1[0] = pos == 2 ? gs : T(0);
          d1[1] = pos == 3 ? gs : T(0);
        } else {
          using V = typename VecN<T, M>::type;
          using I = decltype(V{} == V{});
          using B = typename VecN<std::uint8_t, M>::type;
          const I kx = __builtin_convertvector(loadu<B>(k + y * m + x), I);
          const V z = V{}, gs = loadu<V>(g + o + x) * scale;
          const I on = (kx & kPoolCodePositive) != 0, pos = kx & 3;
          store_interleaved<M>(d0, (on & (pos == 0)) ? gs : z, (on & (pos == 1)) ? gs : z);
          store_interleaved<M>(d1, (on & (pos == 2)) ? gs : z, (on & (pos == 3)) ? gs : z);
        }
      });
    }
  }
  zero_border(gin, S * C, n);
}

template <class T>
void maxpool2_forward(const T* in, int S, int C, int n, T* out) {
  reduce_windows(in, S * C, n / 2, out,
                 [](const auto& a, const auto& b, const auto& c, const auto& d) {
                   return vmax(vmax(a, b), vmax(c, d));
                 });
}

template <class T>
void maxpool2_backward(const T* gout, const T* in, int S, int C, int n, T* gin) {
  maxpool2_backward_impl<T, false>(gout, in, S, C, n, gin, T(1));
}

template <class T>
void maxpool2_relu_backward(const T* gout, const T* in, int S, int C, int n, T* gin, T scale) {
  maxpool2_backward_impl<T, true>(gout, in, S, C, n, gin, scale);
}

template <class T>
void upsample2_forward(const T* in, int S, int C, int n, T* out, Border border) {
  const int m = 2 * n, P = pitch(n), Q = pitch(m);
  const std::size_t pi = plane_size(n), po = plane_size(m);
  for (int sc = 0; sc < S * C; ++sc) {
    const T* a = in + sc * pi;
    T* o = out + sc * po;
    for (int y = 0; y < n; ++y) {
      const T* r = a + (y + 1) * P + 1;
      T* o0 = o + (2 * y + 1) * Q + 1;
      T* o1 = o0 + Q;
      // output pixels 2x and 2x + 1 of rows 2y and 2y + 1 copy input pixel x: the windows of
      // maxpool.
      by_window_groups(n, [&](auto tag, int x) {
        constexpr int M = decltype(tag)::value;
        if constexpr (M == 1) {
          o0[2 * x] = o0[2 * x + 1] = o1[2 * x] = o1[2 * x + 1] = r[x];
        } else {
          const auto v = loadu<typename VecN<T, M>::type>(r + x);
          store_interleaved<M>(o0 + 2 * x, v, v);
          store_interleaved<M>(o1 + 2 * x, v, v);
        }
      });
    }
  }
  if (border == Border::Clear) zero_border(out, S * C, m);
}

template <class T>
void upsample2_backward(const T* gout, int S, int C, int n, T* gin) {
  // Each input pixel fed the four output pixels of its window.
  reduce_windows(
      gout, S * C, n, gin,
      [](const auto& a, const auto& b, const auto& c, const auto& d) { return (a + b) + (c + d); });
}

#define EFFERENCE_NN_POOL(T)                                                                    \
  template void maxpool2_forward<T>(const T*, int, int, int, T*);                               \
  template void maxpool2_backward<T>(const T*, const T*, int, int, int, T*);                    \
  template void maxpool2_relu_backward<T>(const T*, const T*, int, int, int, T*, T);            \
  template void maxpool2_forward_code<T>(const T*, int, int, int, T*, std::uint8_t*, Border);   \
  template void maxpool2_code_backward<T>(const T*, const std::uint8_t*, int, int, int, T*, T); \
  template void upsample2_forward<T>(const T*, int, int, int, T*, Border);                      \
  template void upsample2_backward<T>(const T*, int, int, int, T*);

EFFERENCE_NN_POOL(float)
EFFERENCE_NN_POOL(double)

}  // namespace efference::nn
