#include "train/bench.hpp"

#include <sys/resource.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/huge_pages.hpp"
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

std::string peer_mode(const std::string& variant) {
  return variant == nn::kVariants[0] ? "lean" : "faithful";
}

PeerResult run_peer(const std::string& script, int threads, const std::string& mode,
                    long long samples) {
  // exec: the shell becomes the peer, so a signal that kills it reaches pclose as a signal.
  const std::string cmd = "exec /usr/bin/python3 '" + script + "' --threads " +
                          std::to_string(threads) + " --mode " + mode + " --samples " +
                          std::to_string(samples);
  FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) throw IoError("cannot run " + cmd);
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, f)) out += buf;
  const int rc = ::pclose(f);
  if (rc != 0) {
    // pclose returns a wait status (exit 2 reads as 512): say what happened to the peer.
    const std::string how = rc == -1        ? "could not be waited for"
                            : WIFEXITED(rc) ? "exited with " + std::to_string(WEXITSTATUS(rc))
                            : WIFSIGNALED(rc)
                                ? "was killed by signal " + std::to_string(WTERMSIG(rc))
                                : "failed";
    throw IoError("peer " + how + ": " + cmd);
  }
  const auto j = nlohmann::ordered_json::parse(out, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("samples_per_s") ||
      !j["samples_per_s"].is_number() || !j.contains("flops_per_sample") ||
      !j["flops_per_sample"].is_number())
    throw IoError("peer printed no JSON object with samples_per_s and flops_per_sample (" + cmd +
                  "): " + out);
  return {j["samples_per_s"].get<double>(), j["flops_per_sample"].get<double>(), j.dump()};
}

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
  HugeVector<float> grads(model.num_params());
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

InferResult bench_infer(const std::string& preset, long long samples, int batch) {
  nn::Model model(nn::ModelOptions::variant(preset), 1);
  Rng rng(1, "bench.infer");
  const auto n = static_cast<std::size_t>(batch);
  std::vector<float> img(n * 1024), j(n * 16), c(n * 16), out(n * 1024), miw(n * 3);
  for (auto& v : img) v = static_cast<float>(rng.uniform());
  for (auto& v : j) v = static_cast<float>(rng.uniform());
  for (auto& v : c) v = static_cast<float>(rng.uniform());
  const nn::Batch b{batch, img.data(), j.data(), c.data(), nullptr};
  model.predict(b, out.data(), miw.data());  // warm-up: workspaces, caches
  using clock = std::chrono::steady_clock;
  InferResult r;
  const auto t0 = clock::now();
  while (r.samples < samples) {
    model.predict(b, out.data(), miw.data());
    r.samples += batch;
  }
  r.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  r.samples_per_s = static_cast<double>(r.samples) / r.seconds;
  r.flops_per_sample = model.predict_flops_per_sample();
  r.workspace_mb = static_cast<double>(model.workspace_bytes()) / 1048576.0;
  return r;
}

}  // namespace efference::train
