// The float convolution kernels that training runs (the register-blocked paths of conv.cpp
// and conv_weights.cpp, which the double gradient checks never take: in double every layer
// takes the span kernel) against the naive reference in double, on the same inputs.
//
// The error of an output is measured against the size of what it sums: err = |f - d| / m,
// with f the float kernel's value, d the double reference's and m the reference run on
// |inputs| and |weights| (the sum of the magnitudes of its K terms). The inputs are exact in
// float, so d is the exact sum to about 1e-16. A sum of K float products, each rounded once
// (FMA) or twice, is off by at most gamma_2K = 2Ku / (1 - 2Ku) times m, u = 2^-24, whatever
// the order of the sums (Higham, "Accuracy and Stability of Numerical Algorithms", 3.1), but
// for K in the thousands (the weight gradient sums S n^2 terms) that bound is as large as one
// term's share of m, 1/K, so it would let a dropped term through. Rounding errors of random
// data behave as independent with mean zero, and then the error is below lambda sqrt(K) u m
// with probability at least 1 - 2 exp(-lambda^2 / 2) per output (Higham and Mary, "A new
// approach to probabilistic rounding error analysis", SISC 2019); lambda = 8 puts that at
// 1e-14. The tolerance is the smaller of the two bounds. Measured (both builds, the seed
// below): at most 2.0e-7 in the forward pass and the input gradient (about 3u, against
// tolerances of 1.1e-6 to 8.1e-6) and 9.4e-8 in the weight and bias gradients (against
// 2.7e-6 to 2.2e-5). A kernel that drops or repeats a tap, a channel or a sample, or reads a
// border wrongly, errs by a whole term, about 1/K of m: 20 times the tolerance or more. The
// test prints the measured maximum of every shape beside its tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/rng.hpp"
#include "nn/kernels.hpp"
#include "nn/reference_kernels.hpp"

namespace efference::nn {
namespace {

constexpr std::uint64_t kSeed = 20240611;
constexpr double kUnitRoundoff = 0x1p-24;

// The tolerance for a sum of `terms` float products (see the file comment).
double float_bound(int terms) {
  constexpr double kLambda = 8;
  const double k = 2.0 * terms * kUnitRoundoff;
  return std::min(k / (1 - k), kLambda * std::sqrt(double(terms)) * kUnitRoundoff);
}

std::vector<float> uniform(std::size_t n, const char* purpose, double lo, double hi) {
  Rng r(kSeed, purpose);
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(r.uniform(lo, hi));
  return v;
}

std::vector<double> widen(const std::vector<float>& v) { return {v.begin(), v.end()}; }
std::vector<double> magnitude(const std::vector<float>& v) {
  std::vector<double> m(v.size());
  std::transform(v.begin(), v.end(), m.begin(), [](float x) { return std::fabs(double(x)); });
  return m;
}

// max over i of |f[i] - d[i]| / m[i] (m[i] = 0 only where f and d are both exact zeros).
double max_error(const std::vector<float>& f, const std::vector<double>& d,
                 const std::vector<double>& m) {
  double worst = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double e = std::fabs(double(f[i]) - d[i]);
    worst = std::max(worst, m[i] > 0 ? e / m[i] : e);
  }
  return worst;
}

std::vector<float> packed(const std::vector<float>& dense, int count, int n) {
  std::vector<float> p(static_cast<std::size_t>(count) * plane_size(n));
  pack_planes(dense.data(), count, n, p.data());
  return p;
}

std::vector<float> unpacked(const std::vector<float>& planes, int count, int n) {
  std::vector<float> d(static_cast<std::size_t>(count) * n * n);
  unpack_planes(planes.data(), count, n, d.data());
  return d;
}

struct Shape {
  int S, cin, cout, n;
};

struct Errors {
  double forward, data, weights, bias;
};

// Forward without ReLU (the sum itself), input gradient, weight and bias gradients.
Errors conv_errors(const Shape& s) {
  const auto [S, cin, cout, n] = s;
  const auto in = uniform(std::size_t(S) * cin * n * n, "in", -1, 1);
  const auto w = uniform(std::size_t(cout) * cin * 9, "w", -0.5, 0.5);
  const auto b = uniform(cout, "b", -0.1, 0.1);
  const auto g = uniform(std::size_t(S) * cout * n * n, "gout", -1, 1);
  std::vector<float> outp(std::size_t(S) * cout * plane_size(n)), ginp(packed(in, S * cin, n));
  std::vector<float> wt(w.size()), dw(w.size()), db(cout);
  const auto inp = packed(in, S * cin, n), gp = packed(g, S * cout, n);
  conv3x3_forward(inp.data(), S, cin, cout, n, w.data(), b.data(), outp.data(), false);
  conv3x3_backward_data(gp.data(), S, cin, cout, n, w.data(), ginp.data(), wt.data());
  conv3x3_backward_weights(gp.data(), inp.data(), S, cin, cout, n, dw.data(), db.data(), true);

  // The double reference on the values and on their magnitudes.
  const auto run = [&](const std::vector<double>& i, const std::vector<double>& k,
                       const std::vector<double>& c, const std::vector<double>& go) {
    std::vector<double> out(std::size_t(S) * cout * n * n), gin(i.size()), gw(k.size()), gb(cout);
    reference::conv3x3_forward(i.data(), S, cin, cout, n, k.data(), c.data(), out.data(), false);
    reference::conv3x3_backward(go.data(), i.data(), S, cin, cout, n, k.data(), gin.data(),
                                gw.data(), gb.data());
    return std::vector<std::vector<double>>{out, gin, gw, gb};
  };
  const auto d = run(widen(in), widen(w), widen(b), widen(g));
  const auto m = run(magnitude(in), magnitude(w), magnitude(b), magnitude(g));
  return {max_error(unpacked(outp, S * cout, n), d[0], m[0]),
          max_error(unpacked(ginp, S * cin, n), d[1], m[1]), max_error(dw, d[2], m[2]),
          max_error(db, d[3], m[3])};
}

TEST(ConvFloat, FastKernelsAgreeWithTheDoubleReference) {
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  // Every layer shape of the model (sides 32, 16 and 8: the row and two-row kernels; one
  // output channel: the decoders' last layer) and sides 4 and 12, which take the span kernel.
  const Shape shapes[] = {{2, 1, 8, 32},  {2, 8, 8, 32}, {2, 8, 16, 16}, {2, 16, 16, 16},
                          {3, 16, 32, 8}, {2, 1, 8, 16}, {2, 8, 1, 32},  {3, 32, 32, 8},
                          {2, 8, 8, 4},   {2, 8, 16, 12}};
  Errors worst{};
  for (const Shape& s : shapes) {
    const Errors e = conv_errors(s);
    // Terms per output: forward 9 cin + 1 (the bias), input gradient 9 cout, weight
    // gradient S n^2, bias gradient S n^2.
    const double fwd = float_bound(9 * s.cin + 1), data = float_bound(9 * s.cout);
    const double wgt = float_bound(s.S * s.n * s.n);
    const std::string shape = "S " + std::to_string(s.S) + ", cin " + std::to_string(s.cin) +
                              ", cout " + std::to_string(s.cout) + ", n " + std::to_string(s.n);
    EXPECT_LE(e.forward, fwd) << "forward, " << shape;
    EXPECT_LE(e.data, data) << "input gradient, " << shape;
    EXPECT_LE(e.weights, wgt) << "weight gradient, " << shape;
    EXPECT_LE(e.bias, wgt) << "bias gradient, " << shape;
    std::printf(
        "%-34s max error: forward %.2e (tolerance %.2e), input gradient %.2e (%.2e), "
        "weights %.2e and bias %.2e (%.2e)\n",
        shape.c_str(), e.forward, fwd, e.data, data, e.weights, e.bias, wgt);
    worst = {std::max(worst.forward, e.forward), std::max(worst.data, e.data),
             std::max(worst.weights, e.weights), std::max(worst.bias, e.bias)};
  }
  std::printf("largest: forward %.2e, input gradient %.2e, weights %.2e, bias %.2e\n",
              worst.forward, worst.data, worst.weights, worst.bias);
}

}  // namespace
}  // namespace efference::nn
