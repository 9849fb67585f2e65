#pragma once
// Training speed on synthetic data of the paper's shapes: the benchmark behind
// `efference bench train`, timing exactly model.train_step + Adam.step per batch.
#include <cstdint>
#include <string>

#include "nn/model.hpp"

namespace efference::train {

struct BenchResult {
  std::int64_t samples = 0;
  double seconds = 0, samples_per_s = 0, flops_per_sample = 0, gflops = 0;
  double peak_rss_mb = 0;  // getrusage ru_maxrss of the process
  std::size_t params = 0;
};

// `samples` synthetic samples held like a real run's training set (one epoch, batches of
// `batch`, shuffled), after `warmup` untimed steps.
BenchResult bench_train(const nn::ModelOptions& opts, std::int64_t samples, int batch = 32,
                        int warmup = 10);

// Prediction (dropout off, learned MIW) on random inputs of the paper's shapes, `batch`
// samples per predict() call after one untimed call: the benchmark behind `bench infer`.
struct InferResult {
  long long samples = 0;
  double seconds = 0, samples_per_s = 0, flops_per_sample = 0, workspace_mb = 0;
};
InferResult bench_infer(const std::string& preset, long long samples, int batch);

double peak_rss_mb();
// bench/torch_peer.py of the source tree this binary was built from.
std::string default_peer_script();

// The peer's step for a variant: "faithful" for as-coded, "lean" for paper.
std::string peer_mode(const std::string& variant);
struct PeerResult {
  double samples_per_s = 0, flops_per_sample = 0;
  std::string json;  // the object the peer printed
};
// Runs the peer with Debian's /usr/bin/python3 (torch) on `threads` threads; throws IoError
// when it fails or prints no JSON object with samples_per_s and flops_per_sample.
PeerResult run_peer(const std::string& script, int threads, const std::string& mode,
                    long long samples);

}  // namespace efference::train
