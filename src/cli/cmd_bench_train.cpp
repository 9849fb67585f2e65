#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "train/bench.hpp"

namespace efference::cli {
namespace {

using nlohmann::ordered_json;

int run_bench_train(const Args& args) {
  ArgParser p("efference bench train [options]",
              "Times the training step (model train_step + Adam update, batch 32) on synthetic\n"
              "data of the paper's shapes. --peer also runs the PyTorch peer\n"
              "(bench/torch_peer.py; as-coded <-> faithful, paper <-> lean) with the\n"
              "same threads and samples and reports ratio_vs_peer = ours / peer samples/s.");
  p.option("threads", "T", "OpenMP threads, 0 = all cores", "1");
  p.option("variant", "V", "paper | as-coded", "paper");
  p.option("samples", "N", "timed training samples (held in memory like a run)", "23750");
  p.option("warmup", "K", "untimed warm-up steps", "10");
  p.format_option();
  p.flag("peer", "also run the PyTorch peer");
  p.option("peer-script", "PATH", "the peer script", train::default_peer_script());
  p.option("cpus", "LIST",
           "run ours and the peer on these CPUs only, e.g. 0: both on the same core (a VM's "
           "cores can differ in speed)",
           std::nullopt);
  if (!p.parse(args)) return 0;
  const std::vector<int> cpus = apply_cpus(p);
  const int threads = apply_threads(p);
  const std::string variant = p.get("variant");
  if (variant != "paper" && variant != "as-coded")
    throw UsageError("--variant: expected paper or as-coded, got " + variant);
  const std::string format = p.format();
  const long long samples = p.get_int("samples", 32, 100'000'000);
  const auto opts = nn::ModelOptions::variant(variant);
  const train::BenchResult r =
      train::bench_train(opts, samples, 32, static_cast<int>(p.get_int("warmup", 0, 100000)));

  ordered_json peer;
  double ratio = 0, peer_sps = 0, peer_flops = 0;
  const std::string mode = train::peer_mode(variant);
  if (p.flag_set("peer")) {
    const train::PeerResult pr = train::run_peer(p.get("peer-script"), threads, mode, samples);
    peer = ordered_json::parse(pr.json);
    peer_sps = pr.samples_per_s;
    peer_flops = pr.flops_per_sample;
    ratio = r.samples_per_s / peer_sps;
    // The ratio compares samples/s, which means something only for the same work.
    if (peer_flops != r.flops_per_sample)
      std::fprintf(stderr,
                   "efference bench train: warning: the peer counts %.0f FLOP/sample, efference "
                   "%.0f; the ratio compares different work\n",
                   peer_flops, r.flops_per_sample);
  }
  if (format == "json") {
    ordered_json j = {{"bench", "train"},
                      {"variant", variant},
                      {"threads", threads},
                      {"cpus", cpus},
                      {"batch", 32},
                      {"samples", r.samples},
                      {"seconds", r.seconds},
                      {"samples_per_s", r.samples_per_s},
                      {"flops_per_sample", r.flops_per_sample},
                      {"gflops", r.gflops},
                      {"params", r.params},
                      {"peak_rss_mb", r.peak_rss_mb}};
    if (!peer.is_null()) {
      j["peer_mode"] = mode;
      j["peer_samples_per_s"] = peer_sps;
      j["peer_flops_per_sample"] = peer_flops;
      j["ratio_vs_peer"] = ratio;
      j["peer"] = peer;
    }
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf(
        "train step, %s, %d threads, batch 32, %lld samples: %.1f samples/s, "
        "%.3g MFLOP/sample, %.2f GFLOP/s, peak RSS %.0f MB\n",
        variant.c_str(), threads, static_cast<long long>(r.samples), r.samples_per_s,
        r.flops_per_sample / 1e6, r.gflops, r.peak_rss_mb);
    if (!peer.is_null())
      std::printf("peer (pytorch %s): %.1f samples/s, %.3g MFLOP/sample; ratio %.3g\n",
                  mode.c_str(), peer_sps, peer_flops / 1e6, ratio);
  }
  return 0;
}

Registrar reg{
    {"bench train", "benchmark the training step (optionally against PyTorch)", run_bench_train}};

}  // namespace
}  // namespace efference::cli
