// `efference bench infer`: prediction throughput of the forward model (dropout off, learned
// MIW), with the analytic FLOP count of torch_reference.py for comparison with the peer.
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "nn/model.hpp"

namespace efference::cli {
namespace {

int run(const Args& args) {
  ArgParser p("efference bench infer [--threads T] [--samples N] [--batch B] [--format json]",
              "Times Model::predict on random inputs and prints samples/s and GFLOP/s.");
  p.option("threads", "T", "OpenMP threads (0 = all cores)", "1");
  p.option("samples", "N", "samples to time", "20000");
  p.option("batch", "B", "samples per predict() call", "1250");
  p.option("preset", "NAME", "paper or as-coded (decoder layout; same predict cost)", "paper");
  p.option("format", "FMT", "text or json", "text");
  if (!p.parse(args)) return 0;
  const int threads = apply_threads(p);
  const long long samples = p.get_int("samples", 1, 100000000);
  const int batch = static_cast<int>(p.get_int("batch", 1, 1000000));
  const std::string preset = p.get("preset"), format = p.get("format");
  if (preset != "paper" && preset != "as-coded")
    throw UsageError("--preset: expected paper or as-coded, got '" + preset + "'");
  if (format != "text" && format != "json")
    throw UsageError("--format: expected text or json, got '" + format + "'");

  nn::Model model(nn::ModelOptions::variant(preset), 1);
  Rng rng(1, "bench.infer");
  std::vector<float> img(static_cast<std::size_t>(batch) * 1024), j(batch * 16), c(batch * 16),
      out(static_cast<std::size_t>(batch) * 1024), miw(batch * 3);
  for (auto& v : img) v = static_cast<float>(rng.uniform());
  for (auto& v : j) v = static_cast<float>(rng.uniform());
  for (auto& v : c) v = static_cast<float>(rng.uniform());
  const nn::Batch b{batch, img.data(), j.data(), c.data(), nullptr};
  model.predict(b, out.data(), miw.data());  // warm-up: workspaces, caches
  using clock = std::chrono::steady_clock;
  long long done = 0;
  const auto t0 = clock::now();
  while (done < samples) {
    model.predict(b, out.data(), miw.data());
    done += batch;
  }
  const double dt = std::chrono::duration<double>(clock::now() - t0).count();
  const double sps = static_cast<double>(done) / dt, fps = model.predict_flops_per_sample();
  if (format == "json") {
    const nlohmann::ordered_json j = {
        {"bench", "infer"},          {"preset", preset},
        {"threads", threads},        {"batch", batch},
        {"samples", done},           {"seconds", dt},
        {"samples_per_s", sps},      {"flops_per_sample", fps},
        {"gflops", sps * fps / 1e9}, {"workspace_mb", model.workspace_bytes() / 1048576.0}};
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
