// `efference bench infer`: prediction throughput of the forward model (dropout off, learned
// MIW), with the analytic FLOP count of torch_reference.py for comparison with the peer.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "train/bench.hpp"

namespace efference::cli {
namespace {

int run(const Args& args) {
  ArgParser p("efference bench infer [--threads T] [--samples N] [--batch B] [--format json]",
              "Times Model::predict on random inputs and prints samples/s and GFLOP/s.");
  p.option("threads", "T", "OpenMP threads (0 = all cores)", "1");
  p.option("samples", "N", "samples to time", "20000");
  p.option("batch", "B", "samples per predict() call", "1250");
  p.option("preset", "NAME", "paper or as-coded (decoder layout; same predict cost)", "paper");
  p.format_option();
  if (!p.parse(args)) return 0;
  const int threads = apply_threads(p);
  const long long samples = p.get_int("samples", 1, 100000000);
  const int batch = static_cast<int>(p.get_int("batch", 1, 1000000));
  const std::string preset = p.get_choice("preset", {"paper", "as-coded"}), format = p.format();

  const train::InferResult r = train::bench_infer(preset, samples, batch);
  const double sps = r.samples_per_s, fps = r.flops_per_sample, dt = r.seconds;
  const long long done = r.samples;
  if (format == "json") {
    const nlohmann::ordered_json j = {
        {"bench", "infer"},          {"preset", preset},
        {"threads", threads},        {"batch", batch},
        {"samples", done},           {"seconds", dt},
        {"samples_per_s", sps},      {"flops_per_sample", fps},
        {"gflops", sps * fps / 1e9}, {"workspace_mb", r.workspace_mb}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf(
        "bench infer: %lld samples in %.3f s on %d thread(s): %.1f samples/s, %.2f GFLOP/s"
        " (%.0f FLOP/sample)\n",
        done, dt, threads, sps, sps * fps / 1e9, fps);
  }
  return 0;
}

Registrar reg{{"bench infer", "time forward-model prediction (samples/s, GFLOP/s)", run}};

}  // namespace
}  // namespace efference::cli
