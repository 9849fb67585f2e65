// Times Model::train_step (both presets) and predict, and the optimised conv kernel against
// the naive reference. Usage: nn_bench [threads] [samples]. Speed is reported, not asserted.
#include <omp.h>

#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "core/rng.hpp"
#include "nn/kernels.hpp"
#include "nn/model.hpp"
#include "nn/reference_kernels.hpp"

using namespace efference;
using namespace efference::nn;

namespace {
double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void bench_train(const char* name, const ModelOptions& o, int samples) {
  Model m(o, 1);
  const int B = 32, n = 256;
  Rng r(5);
  std::vector<float> img(n * 1024), j(n * 16), c(n * 16), y(n * 1024), g(m.num_params());
  for (auto& v : img) v = float(r.uniform());
  for (auto& v : j) v = float(r.uniform());
  for (auto& v : c) v = float(r.uniform());
  for (auto& v : y) v = float(r.uniform() * 0.05);
  auto step = [&](int k) {
    const int s = (k * B) % (n - B + 1);
    Batch b{B, img.data() + s * 1024, j.data() + s * 16, c.data() + s * 16, y.data() + s * 1024};
    return m.train_step(b, std::uint64_t(k), g);
  };
  for (int k = 0; k < 5; ++k) step(k);
  const int steps = (samples + B - 1) / B;
  const double t0 = now(), c0 = cpu_now();
  double sink = 0;
  for (int k = 0; k < steps; ++k) sink += step(k).total;
  const double dt = now() - t0, dc = cpu_now() - c0;
  const double sps = steps * B / dt, cpu_sps = steps * B / dc * omp_get_max_threads();
  std::printf(
      "{\"what\":\"train_step\",\"preset\":\"%s\",\"threads\":%d,\"samples_per_s\":%.1f,"
      "\"samples_per_cpu_s_x_threads\":%.1f,\"flops_per_sample\":%.0f,\"gflops\":%.2f,\"workspace_"
      "mb\":%.1f,\"loss\":%.4g}\n",
      name, omp_get_max_threads(), sps, cpu_sps, m.train_flops_per_sample(),
      sps * m.train_flops_per_sample() / 1e9, m.workspace_bytes() / 1048576.0, sink);
}

void bench_conv(int S, int cin, int cout, int n) {
  Rng r(3);
  std::vector<float> in(S * cin * n * n), w(cout * cin * 9), b(cout), out(S * cout * n * n);
  for (auto& v : in) v = float(r.uniform());
  for (auto& v : w) v = float(r.uniform(-0.3, 0.3));
  std::vector<float> inp(S * cin * plane_size(n)), outp(S * cout * plane_size(n));
  pack_planes(in.data(), S * cin, n, inp.data());
  const double macs = double(S) * n * n * cin * cout * 9;
  int reps = 50;
  double t0 = now();
  // The borders as the training step treats them (Kept here, Unread for the input gradient).
  for (int k = 0; k < reps; ++k)
    conv3x3_forward(inp.data(), S, cin, cout, n, w.data(), b.data(), outp.data(), true,
                    Border::Kept);
  const double t_opt = (now() - t0) / reps;
  t0 = now();
  for (int k = 0; k < 3; ++k)
    reference::conv3x3_forward(in.data(), S, cin, cout, n, w.data(), b.data(), out.data(), true);
  const double t_ref = (now() - t0) / 3;
  std::printf(
      "{\"what\":\"conv_forward\",\"cin\":%d,\"cout\":%d,\"n\":%d,\"opt_gflops\":%.2f,"
      "\"naive_gflops\":%.2f}\n",
      cin, cout, n, 2 * macs / t_opt / 1e9, 2 * macs / t_ref / 1e9);
}

// The weight gradient and the input gradient of the same layer, on S samples of padded planes.
void bench_backward(int S, int cin, int cout, int n) {
  Rng r(4);
  std::vector<float> in(S * cin * plane_size(n)), g(S * cout * plane_size(n)), w(cout * cin * 9),
      dw(cout * cin * 9), db(cout), gin(S * cin * plane_size(n)), wt(cout * cin * 9);
  std::vector<float> a(S * cin * n * n), b(S * cout * n * n);
  for (auto& v : a) v = float(r.uniform());
  for (auto& v : b) v = float(r.uniform(-1, 1));
  for (auto& v : w) v = float(r.uniform(-0.3, 0.3));
  pack_planes(a.data(), S * cin, n, in.data());
  pack_planes(b.data(), S * cout, n, g.data());
  const double macs = double(S) * n * n * cin * cout * 9;
  const int reps = 50;
  double t0 = now();
  for (int k = 0; k < reps; ++k)
    conv3x3_backward_weights(g.data(), in.data(), S, cin, cout, n, dw.data(), db.data(), true);
  const double t_w = (now() - t0) / reps;
  t0 = now();
  for (int k = 0; k < reps; ++k)
    conv3x3_backward_data(g.data(), S, cin, cout, n, w.data(), gin.data(), wt.data(),
                          Border::Unread);
  const double t_d = (now() - t0) / reps;
  std::printf(
      "{\"what\":\"conv_backward\",\"cin\":%d,\"cout\":%d,\"n\":%d,\"wgrad_gflops\":%.2f,"
      "\"data_gflops\":%.2f}\n",
      cin, cout, n, 2 * macs / t_w / 1e9, 2 * macs / t_d / 1e9);
}
// Dropout on S samples of C planes (in place) and 2x2 max pooling with codes, forward and
// backward, per element or window.
void bench_dropout(int S, int C, int n) {
  std::vector<float> x(S * C * plane_size(n), 1.0f);
  std::vector<std::uint64_t> keys(S);
  for (int s = 0; s < S; ++s) keys[s] = 1234567ull * (s + 1);
  const int reps = 2000;
  const double t0 = now();
  for (int k = 0; k < reps; ++k) {
    keys[0] += 1;
    dropout_planes(x.data(), S, C, n, keys.data(), dropout_threshold(0.4), 1.0f);
  }
  const double dt = (now() - t0) / reps;
  std::printf("{\"what\":\"dropout\",\"C\":%d,\"n\":%d,\"ns_per_element\":%.3f}\n", C, n,
              dt / (double(S) * C * n * n) * 1e9);
}
void bench_pool(int S, int C, int n) {
  std::vector<float> x(S * C * plane_size(n)), out(S * C * plane_size(n / 2));
  std::vector<std::uint8_t> code(S * C * n * n / 4);
  Rng r(9);
  for (auto& v : x) v = float(r.uniform(-1, 1));
  const int reps = 2000;
  double t0 = now();
  for (int k = 0; k < reps; ++k)
    maxpool2_forward_code(x.data(), S, C, n, out.data(), code.data(), Border::Kept);
  const double df = (now() - t0) / reps;
  t0 = now();
  for (int k = 0; k < reps; ++k)
    maxpool2_code_backward(out.data(), code.data(), S, C, n, x.data(), 1.0f);
  const double db = (now() - t0) / reps;
  const double windows = double(S) * C * n * n / 4;
  std::printf(
      "{\"what\":\"pool\",\"C\":%d,\"n\":%d,\"forward_ns_per_window\":%.3f,"
      "\"backward_ns_per_window\":%.3f}\n",
      C, n, df / windows * 1e9, db / windows * 1e9);
}
}  // namespace

int main(int argc, char** argv) {
  const int threads = argc > 1 ? std::atoi(argv[1]) : 1;
  const int samples = argc > 2 ? std::atoi(argv[2]) : 2000;
  omp_set_num_threads(threads);
  bench_dropout(8, 8, 32);
  bench_dropout(8, 16, 16);
  bench_dropout(8, 32, 8);
  bench_pool(8, 8, 32);
  bench_pool(8, 16, 16);
  bench_pool(8, 32, 8);
  bench_conv(8, 8, 8, 32);
  bench_conv(8, 8, 16, 16);
  bench_conv(8, 16, 16, 16);
  bench_conv(8, 16, 32, 8);
  bench_backward(8, 8, 8, 32);
  bench_backward(8, 8, 16, 16);
  bench_backward(8, 16, 16, 16);
  bench_backward(8, 16, 32, 8);
  bench_backward(8, 8, 1, 32);
  bench_train("as_coded", ModelOptions::as_coded(), samples);
  bench_train("paper", ModelOptions::paper(), samples);
  return 0;
}
