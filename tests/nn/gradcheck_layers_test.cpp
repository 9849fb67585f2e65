// Per-layer gradient checks in double: loss = <r, f(x)> for a fixed random r; analytic
// gradients of every input and parameter tensor against central differences. Inputs are
// drawn away from ReLU and max-pool kinks (pre-activations and window maxima separated).
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "core/rng.hpp"
#include "gradcheck.hpp"
#include "nn/kernels.hpp"

namespace efference::nn {
namespace {

using V = std::vector<double>;
// h = 1e-6 and |f| <= ~100 give a rounding floor eps*|f|/h ~ 2e-8; real bugs give O(1).
constexpr double kTol = 1e-6, kAtol = 1e-7;

V rnd(std::size_t n, std::uint64_t seed, double lo = -1, double hi = 1) {
  Rng r(seed, "gradcheck_layers");
  V v(n);
  for (auto& x : v) x = r.uniform(lo, hi);
  return v;
}
double dot(const V& a, const V& b) {
  return std::inner_product(a.begin(), a.end(), b.begin(), 0.0);
}
std::vector<std::size_t> all(std::size_t n) {
  std::vector<std::size_t> i(n);
  std::iota(i.begin(), i.end(), 0);
  return i;
}
std::vector<std::size_t> some(std::size_t n, std::uint64_t seed, int k = 40) {
  if (n <= static_cast<std::size_t>(k)) return all(n);
  Rng r(seed, "pick");
  std::vector<std::size_t> i;
  for (int j = 0; j < k; ++j) i.push_back(r.below(n));
  return i;
}

// conv + ReLU (+ dropout with a fixed mask) on padded planes
void check_conv(int S, int cin, int cout, int n, bool dropout) {
  const std::size_t ps = plane_size(n);
  V x = rnd(S * cin * n * n, 1, 0, 1), w = rnd(cout * cin * 9, 2, -0.4, 0.4),
    b = rnd(cout, 3, -0.1, 0.1), r = rnd(S * cout * n * n, 4);
  std::vector<std::uint64_t> keys(S);
  for (int s = 0; s < S; ++s) keys[s] = 1000 + s;
  const std::uint32_t thr = dropout_threshold(0.4);
  const double sc = 1 / 0.6;
  V xp(S * cin * ps), y(S * cout * ps), yu(S * cout * n * n);
  auto f = [&] {
    pack_planes(x.data(), S * cin, n, xp.data());
    conv3x3_forward(xp.data(), S, cin, cout, n, w.data(), b.data(), y.data());
    if (dropout) dropout_planes(y.data(), S, cout, n, keys.data(), thr, sc);
    unpack_planes(y.data(), S * cout, n, yu.data());
    return dot(r, yu);
  };
  f();
  V g(S * cout * ps), gx(S * cin * ps), gxu(x.size()), dw(w.size(), 0), db(b.size(), 0),
      wt(cin * cout * 9);
  pack_planes(r.data(), S * cout, n, g.data());
  relu_dropout_backward(g.data(), y.data(), g.size(), dropout ? sc : 1.0);
  conv3x3_backward_weights(g.data(), xp.data(), S, cin, cout, n, dw.data(), db.data(), false);
  conv3x3_backward_data(g.data(), S, cin, cout, n, w.data(), gx.data(), wt.data());
  unpack_planes(gx.data(), S * cin, n, gxu.data());
  test::check_entries("conv.input", x, some(x.size(), 5), gxu, f, kTol, kAtol);
  test::check_entries("conv.kernel", w, some(w.size(), 6), dw, f, kTol, kAtol);
  test::check_entries("conv.bias", b, all(b.size()), db, f, kTol, kAtol);
}

TEST(GradcheckLayers, Conv) {
  check_conv(2, 1, 8, 32, false);
  check_conv(2, 8, 8, 32, true);
  check_conv(2, 8, 16, 16, true);
  check_conv(1, 16, 32, 8, true);
  check_conv(2, 8, 1, 32, false);
  check_conv(2, 1, 8, 16, false);
}

TEST(GradcheckLayers, DenseReluDropout) {
  for (bool relu : {false, true}) {
    const int S = 3, in = 40, out = 24;
    V x = rnd(S * in, 7), K = rnd(in * out, 8, -0.3, 0.3), b = rnd(out, 9, -0.1, 0.1),
      r = rnd(S * out, 10), y(S * out);
    std::vector<std::uint64_t> keys = {11, 12, 13};
    const std::uint32_t thr = dropout_threshold(0.4);
    auto f = [&] {
      dense_forward(x.data(), in, S, in, out, K.data(), b.data(), y.data(), out, relu);
      if (relu) dropout_rows(y.data(), S, out, out, keys.data(), thr, 1 / 0.6);
      return dot(r, y);
    };
    f();
    V g = r, dK(K.size(), 0), db(out, 0), dx(x.size());
    if (relu) relu_dropout_backward(g.data(), y.data(), g.size(), 1 / 0.6);
    dense_backward(x.data(), in, g.data(), out, S, in, out, K.data(), dK.data(), db.data(),
                   dx.data(), in, false, false);
    test::check_entries("dense.input", x, all(x.size()), dx, f, kTol, kAtol);
    test::check_entries("dense.kernel", K, some(K.size(), 14), dK, f, kTol, kAtol);
    test::check_entries("dense.bias", b, all(b.size()), db, f, kTol, kAtol);
  }
}

TEST(GradcheckLayers, MaxPool) {
  const int S = 2, C = 3, n = 8;
  // distinct values, windows' maxima separated by >= 0.01 from the runner-up
  V x(S * C * n * n);
  Rng rr(15);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = 0.02 * static_cast<double>(i % 53) + 0.001 * rr.uniform();
  V r = rnd(S * C * n * n / 4, 16), xp(S * C * plane_size(n)), y(S * C * plane_size(n / 2)),
    yu(r.size());
  auto f = [&] {
    pack_planes(x.data(), S * C, n, xp.data());
    maxpool2_forward(xp.data(), S, C, n, y.data());
    unpack_planes(y.data(), S * C, n / 2, yu.data());
    return dot(r, yu);
  };
  f();
  V g(y.size()), gx(xp.size()), gxu(x.size());
  pack_planes(r.data(), S * C, n / 2, g.data());
  maxpool2_backward(g.data(), xp.data(), S, C, n, gx.data());
  unpack_planes(gx.data(), S * C, n, gxu.data());
  test::check_entries("maxpool.input", x, all(x.size()), gxu, f, kTol, kAtol);
}

TEST(GradcheckLayers, Upsample) {
  const int S = 2, C = 2, n = 8;
  V x = rnd(S * C * n * n, 17), r = rnd(S * C * 4 * n * n, 18);
  V xp(S * C * plane_size(n)), y(S * C * plane_size(2 * n)), yu(r.size());
  auto f = [&] {
    pack_planes(x.data(), S * C, n, xp.data());
    upsample2_forward(xp.data(), S, C, n, y.data());
    unpack_planes(y.data(), S * C, 2 * n, yu.data());
    return dot(r, yu);
  };
  f();
  V g(y.size()), gx(xp.size()), gxu(x.size());
  pack_planes(r.data(), S * C, 2 * n, g.data());
  upsample2_backward(g.data(), S, C, n, gx.data());
  unpack_planes(gx.data(), S * C, n, gxu.data());
  test::check_entries("upsample.input", x, all(x.size()), gxu, f, kTol, kAtol);
}

TEST(GradcheckLayers, ReluDropoutPlanes) {
  const int S = 2, C = 2, n = 16;
  V x = rnd(S * C * n * n, 19), r = rnd(x.size(), 20);
  for (auto& v : x) v += v >= 0 ? 0.05 : -0.05;  // away from the kink
  std::vector<std::uint64_t> keys = {21, 22};
  const std::uint32_t thr = dropout_threshold(0.4);
  V xp(S * C * plane_size(n)), yu(x.size());
  auto f = [&] {
    pack_planes(x.data(), S * C, n, xp.data());
    for (auto& v : xp) v = v > 0 ? v : 0;
    dropout_planes(xp.data(), S, C, n, keys.data(), thr, 1 / 0.6);
    unpack_planes(xp.data(), S * C, n, yu.data());
    return dot(r, yu);
  };
  f();
  V g(xp.size()), gu(x.size());
  pack_planes(r.data(), S * C, n, g.data());
  relu_dropout_backward(g.data(), xp.data(), g.size(), 1 / 0.6);
  unpack_planes(g.data(), S * C, n, gu.data());
  test::check_entries("relu_dropout.input", x, all(x.size()), gu, f, kTol, kAtol);
}

TEST(GradcheckLayers, SoftmaxOfSigmoidGate) {
  const int S = 4;
  V a = rnd(3 * S, 23, -3, 3), r = rnd(3 * S, 24), s(3 * S), w(3 * S);
  auto f = [&] {
    softmax_sigmoid_forward(a.data(), S, s.data(), w.data());
    return dot(r, w);
  };
  f();
  V da(3 * S);
  softmax_sigmoid_backward(r.data(), s.data(), w.data(), S, da.data());
  test::check_entries("gate.input", a, all(a.size()), da, f, kTol, kAtol);
}

TEST(GradcheckLayers, Regularisers) {
  const int B = 5;
  V w = rnd(3 * B, 25, 0.16, 0.57), l = rnd(3 * B, 26, 0, 0.2), r = rnd(3 * B, 27), out(3 * B);
  auto fa = [&] {
    regulariser_ascoded_forward(w.data(), B, 0.05, out.data());
    return dot(r, out);
  };
  fa();
  V dw(3 * B);
  regulariser_ascoded_backward(w.data(), r.data(), B, 0.05, dw.data());
  test::check_entries("regulariser_ascoded.w", w, all(w.size()), dw, fa, kTol, kAtol);
  auto fp = [&] {
    regulariser_paper_forward(w.data(), l.data(), B, 0.05, out.data());
    return dot(r, out);
  };
  fp();
  regulariser_paper_backward(r.data(), B, 0.05, dw.data());
  test::check_entries("regulariser_paper.w", w, all(w.size()), dw, fp, kTol, kAtol);
}

}  // namespace
}  // namespace efference::nn
