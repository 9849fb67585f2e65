#include "nn/reference_kernels.hpp"

#include <cstddef>

namespace efference::nn::reference {

template <class T>
void conv3x3_forward(const T* in, int S, int cin, int cout, int n, const T* w, const T* b, T* out,
                     bool relu) {
  for (int s = 0; s < S; ++s)
    for (int co = 0; co < cout; ++co)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          T acc = b[co];
          for (int ci = 0; ci < cin; ++ci)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                const int yy = y + dy, xx = x + dx;
                if (yy < 0 || yy >= n || xx < 0 || xx >= n) continue;
                acc += w[((co * cin + ci) * 3 + dy + 1) * 3 + dx + 1] *
                       in[((static_cast<std::size_t>(s) * cin + ci) * n + yy) * n + xx];
              }
          if (relu && acc < T(0)) acc = T(0);
          out[((static_cast<std::size_t>(s) * cout + co) * n + y) * n + x] = acc;
        }
}

template <class T>
void conv3x3_backward(const T* gout, const T* in, int S, int cin, int cout, int n, const T* w,
                      T* gin, T* dw, T* db) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(S) * cin * n * n; ++i) gin[i] = 0;
  for (int s = 0; s < S; ++s)
    for (int co = 0; co < cout; ++co)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const T g = gout[((static_cast<std::size_t>(s) * cout + co) * n + y) * n + x];
          db[co] += g;
          for (int ci = 0; ci < cin; ++ci)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                const int yy = y + dy, xx = x + dx;
                if (yy < 0 || yy >= n || xx < 0 || xx >= n) continue;
                const std::size_t ii = ((static_cast<std::size_t>(s) * cin + ci) * n + yy) * n + xx;
                const int wi = ((co * cin + ci) * 3 + dy + 1) * 3 + dx + 1;
                dw[wi] += g * in[ii];
                gin[ii] += g * w[wi];
              }
        }
}

template <class T>
void maxpool2_forward(const T* in, int S, int C, int n, T* out) {
  const int m = n / 2;
  for (int sc = 0; sc < S * C; ++sc)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x) {
        T best = in[(static_cast<std::size_t>(sc) * n + 2 * y) * n + 2 * x];
        for (int k = 1; k < 4; ++k) {
          const T v = in[(static_cast<std::size_t>(sc) * n + 2 * y + k / 2) * n + 2 * x + k % 2];
          if (v > best) best = v;
        }
        out[(static_cast<std::size_t>(sc) * m + y) * m + x] = best;
      }
}

template <class T>
void maxpool2_backward(const T* gout, const T* in, int S, int C, int n, T* gin) {
  const int m = n / 2;
  for (std::size_t i = 0; i < static_cast<std::size_t>(S) * C * n * n; ++i) gin[i] = 0;
  for (int sc = 0; sc < S * C; ++sc)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x) {
        int arg = 0;
        T best = in[(static_cast<std::size_t>(sc) * n + 2 * y) * n + 2 * x];
        for (int k = 1; k < 4; ++k) {
          const T v = in[(static_cast<std::size_t>(sc) * n + 2 * y + k / 2) * n + 2 * x + k % 2];
          if (v > best) best = v, arg = k;
        }
        gin[(static_cast<std::size_t>(sc) * n + 2 * y + arg / 2) * n + 2 * x + arg % 2] =
            gout[(static_cast<std::size_t>(sc) * m + y) * m + x];
      }
}

template <class T>
void upsample2_forward(const T* in, int S, int C, int n, T* out) {
  const int m = 2 * n;
  for (int sc = 0; sc < S * C; ++sc)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x)
        out[(static_cast<std::size_t>(sc) * m + y) * m + x] =
            in[(static_cast<std::size_t>(sc) * n + y / 2) * n + x / 2];
}

template <class T>
void upsample2_backward(const T* gout, int S, int C, int n, T* gin) {
  const int m = 2 * n;
  for (std::size_t i = 0; i < static_cast<std::size_t>(S) * C * n * n; ++i) gin[i] = 0;
  for (int sc = 0; sc < S * C; ++sc)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x)
        gin[(static_cast<std::size_t>(sc) * n + y / 2) * n + x / 2] +=
            gout[(static_cast<std::size_t>(sc) * m + y) * m + x];
}

template <class T>
void dense_forward(const T* X, int S, int in, int out, const T* K, const T* b, T* Y, bool relu) {
  for (int s = 0; s < S; ++s)
    for (int o = 0; o < out; ++o) {
      T acc = b[o];
      for (int i = 0; i < in; ++i) acc += X[s * in + i] * K[i * out + o];
      Y[s * out + o] = relu && acc < T(0) ? T(0) : acc;
    }
}

template <class T>
void dense_backward(const T* X, const T* dY, int S, int in, int out, const T* K, T* dK, T* db,
                    T* dX) {
  for (int s = 0; s < S; ++s)
    for (int i = 0; i < in; ++i) {
      T acc = 0;
      for (int o = 0; o < out; ++o) {
        acc += dY[s * out + o] * K[i * out + o];
        dK[i * out + o] += X[s * in + i] * dY[s * out + o];
      }
      dX[s * in + i] = acc;
    }
  for (int s = 0; s < S; ++s)
    for (int o = 0; o < out; ++o) db[o] += dY[s * out + o];
}

#define EFFERENCE_NN_REF_INSTANTIATE(T)                                                            \
  template void conv3x3_forward<T>(const T*, int, int, int, int, const T*, const T*, T*, bool);    \
  template void conv3x3_backward<T>(const T*, const T*, int, int, int, int, const T*, T*, T*, T*); \
  template void maxpool2_forward<T>(const T*, int, int, int, T*);                                  \
  template void maxpool2_backward<T>(const T*, const T*, int, int, int, T*);                       \
  template void upsample2_forward<T>(const T*, int, int, int, T*);                                 \
  template void upsample2_backward<T>(const T*, int, int, int, T*);                                \
  template void dense_forward<T>(const T*, int, int, int, const T*, const T*, T*, bool);           \
  template void dense_backward<T>(const T*, const T*, int, int, int, const T*, T*, T*, T*);

EFFERENCE_NN_REF_INSTANTIATE(float)
EFFERENCE_NN_REF_INSTANTIATE(double)

}  // namespace efference::nn::reference
