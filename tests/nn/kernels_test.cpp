// Optimised padded-plane kernels against the naive reference kernels, in float and double.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "core/rng.hpp"
#include "nn/kernels.hpp"
#include "nn/reference_kernels.hpp"

// GCC 12 reports false -W(maybe-)uninitialized inside Eigen's AVX-512 packet code.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <Eigen/Core>

namespace efference::nn {
namespace {

template <class T>
std::vector<T> rnd(std::size_t n, std::uint64_t seed, double lo = -1, double hi = 1) {
  Rng r(seed, "kernels_test");
  std::vector<T> v(n);
  for (auto& x : v) x = T(r.uniform(lo, hi));
  return v;
}

template <class T>
void expect_close(const std::vector<T>& a, const std::vector<T>& b, double tol, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    ASSERT_NEAR(double(a[i]), double(b[i]), tol * (1 + std::fabs(double(b[i]))))
        << what << " " << i;
}

template <class T>
void conv_agrees(int S, int cin, int cout, int n, double tol) {
  const std::size_t ps = plane_size(n);
  auto in = rnd<T>(S * cin * n * n, 1, 0, 1);
  auto w = rnd<T>(cout * cin * 9, 2, -0.5, 0.5);
  auto b = rnd<T>(cout, 3, -0.1, 0.1);
  auto gpre = rnd<T>(S * cout * n * n, 4);  // gradient at the pre-activation
  std::vector<T> out_ref(S * cout * n * n), out(S * cout * n * n);
  reference::conv3x3_forward(in.data(), S, cin, cout, n, w.data(), b.data(), out_ref.data(), true);
  std::vector<T> inp(S * cin * ps), outp(S * cout * ps);
  pack_planes(in.data(), S * cin, n, inp.data());
  conv3x3_forward(inp.data(), S, cin, cout, n, w.data(), b.data(), outp.data());
  unpack_planes(outp.data(), S * cout, n, out.data());
  expect_close(out, out_ref, tol, "forward");
  // borders stay zero
  std::vector<T> repacked(S * cout * ps);
  pack_planes(out.data(), S * cout, n, repacked.data());
  for (std::size_t i = 0; i < repacked.size(); ++i) ASSERT_EQ(repacked[i], outp[i]) << i;

  std::vector<T> gin_ref(S * cin * n * n), dw_ref(w.size(), 0), db_ref(cout, 0);
  reference::conv3x3_backward(gpre.data(), in.data(), S, cin, cout, n, w.data(), gin_ref.data(),
                              dw_ref.data(), db_ref.data());
  // The gradient buffers start as garbage: the first write assigns.
  std::vector<T> gp(S * cout * ps), ginp(S * cin * ps), gin(S * cin * n * n), dw(w.size(), T(7)),
      db(cout, T(7)), wt(cin * cout * 9);
  pack_planes(gpre.data(), S * cout, n, gp.data());
  conv3x3_backward_data(gp.data(), S, cin, cout, n, w.data(), ginp.data(), wt.data());
  conv3x3_backward_weights(gp.data(), inp.data(), S, cin, cout, n, dw.data(), db.data(), true);
  unpack_planes(ginp.data(), S * cin, n, gin.data());
  expect_close(gin, gin_ref, tol, "backward data");
  expect_close(dw, dw_ref, tol * n * n * S, "backward weights");
  expect_close(db, db_ref, tol * n * n * S, "backward bias");
  // A second write adds.
  conv3x3_backward_weights(gp.data(), inp.data(), S, cin, cout, n, dw.data(), db.data(), false);
  for (auto* v : {&dw_ref, &db_ref})
    for (auto& x : *v) x *= 2;
  expect_close(dw, dw_ref, tol * n * n * S, "accumulated weights");
  expect_close(db, db_ref, tol * n * n * S, "accumulated bias");
}

TEST(Kernels, ConvAgreesWithReference) {
  // every (cin, cout, n) of the model, both scalars
  const int shapes[][3] = {{1, 8, 32},  {8, 8, 32}, {8, 16, 16}, {16, 16, 16},
                           {16, 32, 8}, {1, 8, 16}, {8, 1, 32}};
  for (const auto& s : shapes) {
    conv_agrees<double>(3, s[0], s[1], s[2], 1e-12);
    conv_agrees<float>(2, s[0], s[1], s[2], 1e-5);
  }
}

// planes (count planes of side n) hold zeros wherever they are not interior pixels.
template <class T>
void expect_zero_outside(const std::vector<T>& planes, int count, int n, const char* what) {
  std::vector<T> inner(static_cast<std::size_t>(count) * n * n), again(planes.size());
  unpack_planes(planes.data(), count, n, inner.data());
  pack_planes(inner.data(), count, n, again.data());
  EXPECT_EQ(again, planes) << what << ": borders or slack not zero";
}

template <class T>
void pool_upsample_agree(int S, int C, int n) {
  const std::size_t ps = plane_size(n), ph = plane_size(n / 2), pd = plane_size(2 * n);
  auto in = rnd<T>(S * C * n * n, 5, 0, 1);
  // Outputs start as garbage: every kernel writes its borders too.
  std::vector<T> inp(S * C * ps), outp(S * C * ph, T(7)), out(S * C * n * n / 4), ref(out.size());
  pack_planes(in.data(), S * C, n, inp.data());
  maxpool2_forward(inp.data(), S, C, n, outp.data());
  unpack_planes(outp.data(), S * C, n / 2, out.data());
  reference::maxpool2_forward(in.data(), S, C, n, ref.data());
  EXPECT_EQ(out, ref);
  expect_zero_outside(outp, S * C, n / 2, "pool forward");
  auto g = rnd<T>(out.size(), 6);
  std::vector<T> gp(S * C * ph), ginp(S * C * ps, T(7)), gin(in.size()), gref(in.size());
  pack_planes(g.data(), S * C, n / 2, gp.data());
  maxpool2_backward(gp.data(), inp.data(), S, C, n, ginp.data());
  unpack_planes(ginp.data(), S * C, n, gin.data());
  reference::maxpool2_backward(g.data(), in.data(), S, C, n, gref.data());
  EXPECT_EQ(gin, gref);
  expect_zero_outside(ginp, S * C, n, "pool backward");

  std::vector<T> up(S * C * pd, T(7)), upu(S * C * 4 * n * n), upr(upu.size());
  upsample2_forward(inp.data(), S, C, n, up.data());
  unpack_planes(up.data(), S * C, 2 * n, upu.data());
  reference::upsample2_forward(in.data(), S, C, n, upr.data());
  EXPECT_EQ(upu, upr);
  expect_zero_outside(up, S * C, 2 * n, "upsample forward");
  auto gu = rnd<T>(upu.size(), 7);
  std::vector<T> gup(S * C * pd), gdp(S * C * ps, T(7)), gd(in.size()), gdr(in.size());
  pack_planes(gu.data(), S * C, 2 * n, gup.data());
  upsample2_backward(gup.data(), S, C, n, gdp.data());
  unpack_planes(gdp.data(), S * C, n, gd.data());
  reference::upsample2_backward(gu.data(), S, C, n, gdr.data());
  expect_close(gd, gdr, 1e-6, "upsample backward");
  expect_zero_outside(gdp, S * C, n, "upsample backward");
}

TEST(Kernels, PoolAndUpsampleAgreeWithReference) {
  pool_upsample_agree<float>(2, 8, 32);
  pool_upsample_agree<double>(2, 16, 8);
  pool_upsample_agree<float>(3, 8, 16);
  // other row widths: pools of 12, 6 and 3 windows a row (the 4-wide and the one-at-a-time
  // paths), upsampling rows of 24, 12 and 6
  pool_upsample_agree<float>(2, 3, 24);
  pool_upsample_agree<double>(1, 2, 12);
  pool_upsample_agree<float>(1, 2, 6);
}

// A ReLU-and-dropout output: about half zeros, and values from a few levels, so pooling
// windows hold ties (the first maximum takes the gradient).
template <class T>
std::vector<T> relu_like(std::size_t n, std::uint64_t seed) {
  Rng r(seed, "kernels_test_relu");
  std::vector<T> v(n);
  for (auto& x : v) x = r.uniform(0, 1) < 0.5 ? T(0) : T(0.25) * T(1 + r.below(3));
  return v;
}

// The pool's fused mask against maxpool2_backward followed by relu_dropout_backward: the same
// bits; and the routing of ties.
template <class T>
void fused_masks_match(int S, int C, int n) {
  const std::size_t ps = plane_size(n), ph = plane_size(n / 2);
  const T scale = T(1) / T(0.6);
  auto y = relu_like<T>(S * C * n * n, 12);
  std::vector<T> yp(S * C * ps);
  pack_planes(y.data(), S * C, n, yp.data());
  auto g = rnd<T>(S * C * n * n / 4, 13);
  std::vector<T> gp(S * C * ph), two(S * C * ps), fused(S * C * ps, T(7));
  pack_planes(g.data(), S * C, n / 2, gp.data());
  maxpool2_backward(gp.data(), yp.data(), S, C, n, two.data());
  relu_dropout_backward(two.data(), yp.data(), two.size(), scale);
  maxpool2_relu_backward(gp.data(), yp.data(), S, C, n, fused.data(), scale);
  EXPECT_EQ(fused, two) << "pool, n = " << n;
  // The codes give the same bits without the inputs, and the forward pass's output.
  std::vector<T> pooled(S * C * ph, T(7)), pooled_ref(S * C * ph), coded(S * C * ps, T(7));
  std::vector<std::uint8_t> code(S * C * n * n / 4, 99);
  maxpool2_forward_code(yp.data(), S, C, n, pooled.data(), code.data());
  maxpool2_forward(yp.data(), S, C, n, pooled_ref.data());
  EXPECT_EQ(pooled, pooled_ref) << "pool forward with codes, n = " << n;
  maxpool2_code_backward(gp.data(), code.data(), S, C, n, coded.data(), scale);
  EXPECT_EQ(coded, fused) << "pool backward from codes, n = " << n;
  // Windows whose maximum is negative or zero (with ties) take no gradient.
  std::vector<T> yn(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) yn[i] = y[i] - T(0.25);
  pack_planes(yn.data(), S * C, n, yp.data());
  maxpool2_relu_backward(gp.data(), yp.data(), S, C, n, fused.data(), scale);
  maxpool2_forward_code(yp.data(), S, C, n, pooled.data(), code.data());
  maxpool2_code_backward(gp.data(), code.data(), S, C, n, coded.data(), scale);
  EXPECT_EQ(coded, fused) << "pool backward from codes, negative windows, n = " << n;
  pack_planes(y.data(), S * C, n, yp.data());
  std::vector<T> gin(S * C * n * n), gref(gin.size()), ginp(S * C * ps);
  auto g2 = rnd<T>(S * C * n * n / 4, 14);
  pack_planes(g2.data(), S * C, n / 2, gp.data());
  maxpool2_backward(gp.data(), yp.data(), S, C, n, ginp.data());
  unpack_planes(ginp.data(), S * C, n, gin.data());
  reference::maxpool2_backward(g2.data(), y.data(), S, C, n, gref.data());
  EXPECT_EQ(gin, gref) << "pool with ties, n = " << n;
}

TEST(Kernels, FusedPoolMaskGivesTheBitsOfTheTwoPasses) {
  fused_masks_match<float>(2, 8, 32);
  fused_masks_match<float>(2, 16, 16);
  fused_masks_match<double>(2, 16, 8);
  fused_masks_match<float>(2, 32, 8);  // 8x8 and 16x16 stack rows of windows in a vector
  fused_masks_match<float>(1, 8, 24);
  fused_masks_match<double>(1, 2, 12);  // rows of 6 windows: the one-at-a-time path
}

template <class T>
void dense_agrees(int S, int in, int out, int ld_extra, double tol) {
  auto X = rnd<T>(S * in, 8), K = rnd<T>(in * out, 9, -0.3, 0.3), b = rnd<T>(out, 10);
  std::vector<T> Y(S * (out + ld_extra)), Yr(S * out);
  dense_forward(X.data(), in, S, in, out, K.data(), b.data(), Y.data(), out + ld_extra, true);
  reference::dense_forward(X.data(), S, in, out, K.data(), b.data(), Yr.data(), true);
  for (int s = 0; s < S; ++s)
    for (int o = 0; o < out; ++o) ASSERT_NEAR(Y[s * (out + ld_extra) + o], Yr[s * out + o], tol);
  auto dY = rnd<T>(S * out, 11);
  std::vector<T> dK(K.size(), T(7)), db(out, T(7)), dX(X.size()), dKr(K.size(), 0), dbr(out, 0),
      dXr(X.size());
  dense_backward(X.data(), in, dY.data(), out, S, in, out, K.data(), dK.data(), db.data(),
                 dX.data(), in, false, true);
  reference::dense_backward(X.data(), dY.data(), S, in, out, K.data(), dKr.data(), dbr.data(),
                            dXr.data());
  expect_close(dK, dKr, tol, "dK");
  expect_close(db, dbr, tol, "db");
  expect_close(dX, dXr, tol, "dX");
}

TEST(Kernels, DenseAgreesWithReference) {
  dense_agrees<float>(5, 512, 256, 512, 1e-4);
  dense_agrees<double>(3, 768, 16, 0, 1e-12);
  dense_agrees<float>(8, 16, 32, 0, 1e-5);
}

// dense_backward's input gradient gives the bits of the Eigen product that computed it
// before, for every dense layer of the model with an input gradient, shard sizes 1-16,
// leading dimensions wider than the rows, assigned and accumulated; from K and from its
// transpose (the training step's path).
TEST(Kernels, DenseInputGradientIsEigensProductBitForBit) {
  using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using CMap = Eigen::Map<const RowMat, 0, Eigen::OuterStride<>>;
  using MMap = Eigen::Map<RowMat, 0, Eigen::OuterStride<>>;
  const int shapes[][2] = {{512, 256}, {32, 64},  {64, 128}, {128, 256},
                           {256, 256}, {768, 16}, {16, 3}};
  std::uint64_t seed = 20;
  for (const auto& sh : shapes)
    for (int S = 1; S <= 16; ++S)
      for (bool accumulate : {false, true}) {
        const int in = sh[0], out = sh[1], lddy = out + 5, lddx = in + 3;
        const auto dY = rnd<float>(static_cast<std::size_t>(S) * lddy, ++seed);
        const auto K = rnd<float>(static_cast<std::size_t>(in) * out, ++seed);
        const auto X = rnd<float>(static_cast<std::size_t>(S) * in, ++seed);
        auto dX = rnd<float>(static_cast<std::size_t>(S) * lddx, ++seed);
        auto want = dX, dXt = dX;
        std::vector<float> dK(K.size()), db(out), Kt(K.size());
        dense_backward(X.data(), in, dY.data(), lddy, S, in, out, K.data(), dK.data(), db.data(),
                       dX.data(), lddx, accumulate, true);
        transpose_kernel(K.data(), in, out, Kt.data());
        dense_backward(X.data(), in, dY.data(), lddy, S, in, out, K.data(), dK.data(), db.data(),
                       dXt.data(), lddx, accumulate, true, Kt.data());
        const CMap g(dY.data(), S, out, Eigen::OuterStride<>(lddy));
        const CMap k(K.data(), in, out, Eigen::OuterStride<>(out));
        MMap w(want.data(), S, in, Eigen::OuterStride<>(lddx));
        if (accumulate)
          w.noalias() += g * k.transpose();
        else
          w.noalias() = g * k.transpose();
        int differ = 0, differ_t = 0;
        for (std::size_t i = 0; i < dX.size(); ++i) {
          differ += std::memcmp(&dX[i], &want[i], sizeof(float)) != 0;
          differ_t += std::memcmp(&dXt[i], &want[i], sizeof(float)) != 0;
        }
        EXPECT_EQ(differ, 0) << in << "x" << out << " S " << S << " accumulate " << accumulate;
        EXPECT_EQ(differ_t, 0) << in << "x" << out << " S " << S << " accumulate " << accumulate
                               << " (from K transposed)";
      }
}

// out[s][co] on padded planes as the kernels sum it, one pixel at a time: bias, then input
// channel by input channel, tap by tap, each a fused multiply-add where the build has them
// (as the kernels' vector code is compiled); zero outside the interior.
std::vector<float> conv_in_scalar_order(const std::vector<float>& in, int S, int cin, int cout,
                                        int n, const float* w, const float* b, bool relu) {
  const std::size_t ps = plane_size(n);
  const int P = pitch(n);
  std::vector<float> out(S * cout * ps, 0.0f);
  for (int s = 0; s < S; ++s)
    for (int co = 0; co < cout; ++co)
      for (int y = 1; y <= n; ++y)
        for (int x = 1; x <= n; ++x) {
          const int q = y * P + x;
          float acc = 0.0f + (b ? b[co] : 0.0f);
          for (int ci = 0; ci < cin; ++ci)
            for (int t = 0; t < 9; ++t) {
              const float wv = w[(co * cin + ci) * 9 + t];
              const float xv = in[(s * cin + ci) * ps + q + (t / 3 - 1) * P + t % 3 - 1];
#ifdef __FMA__
              acc = std::fma(wv, xv, acc);
#else
              acc = acc + wv * xv;
#endif
            }
          out[(s * cout + co) * ps + q] = relu && !(acc > 0.0f) ? 0.0f : acc;
        }
  return out;
}

// Every blocking of the forward and input-gradient kernels (whole rows on sides 16 and 32,
// two rows a vector on side 8, three vectors or fewer a block, across samples) gives each
// pixel the sum of the scalar loop above, bit for bit, into buffers full of garbage
// (Border::Clear).
TEST(Kernels, ConvBlockingsSumInTheScalarOrder) {
  const int shapes[][3] = {{1, 8, 32}, {8, 8, 32}, {8, 16, 16}, {16, 16, 16}, {16, 32, 8},
                           {1, 8, 16}, {8, 1, 32}, {8, 1, 16},  {32, 16, 8},  {16, 8, 16}};
  for (const auto& sh : shapes)
    for (int S : {1, 2, 3, 5}) {
      const int cin = sh[0], cout = sh[1], n = sh[2];
      const std::size_t ps = plane_size(n);
      const auto in = rnd<float>(static_cast<std::size_t>(S) * cin * n * n, 11, 0, 1);
      const auto w = rnd<float>(static_cast<std::size_t>(cout) * cin * 9, 12, -0.5, 0.5);
      const auto b = rnd<float>(cout, 13, -0.1, 0.1);
      std::vector<float> inp(S * cin * ps), out(S * cout * ps, 7.0f);
      pack_planes(in.data(), S * cin, n, inp.data());
      conv3x3_forward(inp.data(), S, cin, cout, n, w.data(), b.data(), out.data());
      const auto want = conv_in_scalar_order(inp, S, cin, cout, n, w.data(), b.data(), true);
      EXPECT_EQ(std::memcmp(out.data(), want.data(), out.size() * sizeof(float)), 0)
          << cin << "->" << cout << " n " << n << " S " << S;
      // The input gradient: the forward sum with the kernel transposed and flipped.
      std::vector<float> wt(cin * cout * 9), gin(S * cin * ps, 7.0f);
      conv3x3_backward_data(want.data(), S, cin, cout, n, w.data(), gin.data(), wt.data());
      std::vector<float> flipped(wt.size());
      for (int co = 0; co < cout; ++co)
        for (int ci = 0; ci < cin; ++ci)
          for (int t = 0; t < 9; ++t)
            flipped[(ci * cout + co) * 9 + 8 - t] = w[(co * cin + ci) * 9 + t];
      const auto gwant =
          conv_in_scalar_order(want, S, cout, cin, n, flipped.data(), nullptr, false);
      EXPECT_EQ(std::memcmp(gin.data(), gwant.data(), gin.size() * sizeof(float)), 0)
          << cin << "->" << cout << " n " << n << " S " << S << " backward data";
    }
}

template <class T>
void transposes(int in, int out) {
  const auto K = rnd<T>(static_cast<std::size_t>(in) * out, 7 + in + out);
  std::vector<T> Kt(K.size(), T(-1));  // -1 is not among rnd's values
  transpose_kernel(K.data(), in, out, Kt.data());
  constexpr int VL = 64 / sizeof(T);
  int wrong = 0;
  for (int i = 0; i < in; ++i)
    for (int o = 0; o < out; ++o)
      wrong += Kt[static_cast<std::size_t>(i / VL) * out * VL + o * VL + i % VL] !=
               K[static_cast<std::size_t>(i) * out + o];
  EXPECT_EQ(wrong, 0) << in << "x" << out;
}

// The in-register tiles and the element-by-element columns left over; every block filled.
TEST(Kernels, TransposeKernel) {
  for (const auto& sh : {std::pair{512, 256}, {16, 3}, {768, 16}, {48, 19}, {16, 16}, {32, 40}}) {
    transposes<float>(sh.first, sh.second);
    transposes<double>(sh.first, sh.second);
  }
}

TEST(Kernels, DropoutRateDeterminismAndLayout) {
  const std::uint32_t thr = dropout_threshold(0.4);
  std::vector<float> m(100000);
  dropout_mask<float>(12345, int(m.size()), thr, 1 / 0.6f, m.data());
  int kept = 0;
  for (float v : m) {
    ASSERT_TRUE(v == 0.0f || v == 1 / 0.6f);
    kept += v != 0;
  }
  EXPECT_NEAR(kept / 1e5, 0.6, 0.005);
  // The plane and row forms apply exactly this mask, element e = c*n*n + y*n + x of sample
  // s under key s, on every side the model uses (and one it does not), in place and from
  // another buffer, and on rows with a tail shorter than a vector.
  const std::uint64_t keys[2] = {777, 4242};
  const std::uint64_t key = keys[0];
  for (const int n : {8, 12, 16, 32}) {
    const int C = 3, S = 2, per = C * n * n;
    auto x = rnd<float>(S * per, 12, 0.1, 1);
    std::vector<float> xp(S * C * plane_size(n)), back(x.size());
    pack_planes(x.data(), S * C, n, xp.data());
    std::vector<float> out(xp.size(), 5.0f);
    dropout_planes(out.data(), S, C, n, keys, thr, 1 / 0.6f, static_cast<const float*>(xp.data()));
    dropout_planes(xp.data(), S, C, n, keys, thr, 1 / 0.6f);
    std::vector<float> mk(x.size());
    for (int s = 0; s < S; ++s)
      dropout_mask<float>(keys[s], per, thr, 1 / 0.6f, mk.data() + s * per);
    for (const auto* planes : {&xp, &out}) {
      unpack_planes(planes->data(), S * C, n, back.data());
      for (std::size_t i = 0; i < x.size(); ++i)
        ASSERT_EQ(back[i], x[i] * mk[i]) << n << " " << i << (planes == &out ? " from src" : "");
    }
    for (const int len : {64, 13, 5}) {
      std::vector<float> row(x.begin(), x.begin() + len);
      dropout_rows(row.data(), 1, len, len, &key, thr, 1 / 0.6f);
      for (int i = 0; i < len; ++i) ASSERT_EQ(row[i], x[i] * mk[i]) << len << " " << i;
    }
  }
}

TEST(Kernels, GateWeightsSumToOne) {
  auto a = rnd<double>(30, 13, -4, 4);
  std::vector<double> s(30), w(30);
  softmax_sigmoid_forward(a.data(), 10, s.data(), w.data());
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(w[3 * i] + w[3 * i + 1] + w[3 * i + 2], 1.0, 1e-15);
}

}  // namespace
}  // namespace efference::nn
