#include "train/bench.hpp"

#include <sys/resource.h>

#include <chrono>

#include "core/rng.hpp"
#include "train/adam.hpp"
#include "train/samples.hpp"

namespace efference::train {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // kB on Linux
}

std::string default_peer_script() { return EFFERENCE_PEER_SCRIPT; }

BenchResult bench_train(const nn::ModelOptions& opts, std::int64_t samples, int batch, int warmup) {
  // Same value ranges as the peer: inputs uniform in [0, 1], flow uniform in [0, 0.05].
  SampleSet set;
  set.resize(samples);
  Rng rng(1, "bench-train-data");
  for (auto& x : set.image) x = static_cast<std::uint8_t>(rng.below(256));
  for (auto& x : set.joints) x = static_cast<float>(rng.uniform());
  for (auto& x : set.commands) x = static_cast<float>(rng.uniform());
  for (auto& x : set.flow) x = static_cast<float>(0.05 * rng.uniform());

  nn::Model model(opts, 1);
  Adam adam(model.num_params());
  std::vector<float> grads(model.num_params());
  BatchBuffer buf(batch);
  const auto perm = epoch_permutation(samples, 1, 0, 0);
  auto batch_at = [&](std::int64_t first) {
    const auto k = std::min<std::int64_t>(batch, samples - first);
    return buf.gather(
        set, std::span(perm).subspan(static_cast<std::size_t>(first), static_cast<std::size_t>(k)));
  };
  for (int w = 0; w < warmup; ++w) {
    const nn::Batch b = batch_at((static_cast<std::int64_t>(w) * batch) % samples);
    model.train_step(b, static_cast<std::uint64_t>(w), grads);
    adam.step(model.params(), grads);
  }
  double seconds = 0;
  std::uint64_t step = 0;
  for (std::int64_t first = 0; first < samples; first += batch, ++step) {
    const nn::Batch b = batch_at(first);
    const auto t0 = std::chrono::steady_clock::now();
    model.train_step(b, 1000 + step, grads);
    adam.step(model.params(), grads);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  BenchResult r;
  r.samples = samples;
  r.seconds = seconds;
  r.samples_per_s = static_cast<double>(samples) / seconds;
  r.flops_per_sample = model.train_flops_per_sample();
  r.gflops = r.flops_per_sample * r.samples_per_s / 1e9;
  r.peak_rss_mb = peak_rss_mb();
  r.params = model.num_params();
  return r;
}

}  // namespace efference::train
