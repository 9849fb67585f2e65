#pragma once
// Naive reference kernels on plain (S, C, n, n) tensors: the obvious loops, used by the tests
// to check the optimised padded-plane kernels in kernels.hpp.
namespace efference::nn::reference {

// in (S, cin, n, n), w (cout, cin, 3, 3), b (cout) -> out (S, cout, n, n), same padding,
// relu if asked.
template <class T>
void conv3x3_forward(const T* in, int S, int cin, int cout, int n, const T* w, const T* b, T* out,
                     bool relu);
// gout (S, cout, n, n) is the gradient at the pre-activation.
template <class T>
void conv3x3_backward(const T* gout, const T* in, int S, int cin, int cout, int n, const T* w,
                      T* gin, T* dw, T* db);
template <class T>
void maxpool2_forward(const T* in, int S, int C, int n, T* out);
template <class T>
void maxpool2_backward(const T* gout, const T* in, int S, int C, int n, T* gin);
template <class T>
void upsample2_forward(const T* in, int S, int C, int n, T* out);
template <class T>
void upsample2_backward(const T* gout, int S, int C, int n, T* gin);
// X (S, in), K (in, out)
template <class T>
void dense_forward(const T* X, int S, int in, int out, const T* K, const T* b, T* Y, bool relu);
template <class T>
void dense_backward(const T* X, const T* dY, int S, int in, int out, const T* K, T* dK, T* db,
                    T* dX);

}  // namespace efference::nn::reference
