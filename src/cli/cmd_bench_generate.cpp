#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli/args.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "generate/bench.hpp"

namespace efference::cli {
namespace {

int run_bench_generate(const Args& args) {
  ArgParser p(
      "efference bench generate [SCENARIO.toml] [--threads T] [--samples N] [--format json]",
      "Times the generation pipeline (simulate, render, flow, label, write a temporary\n"
      "file that is then deleted). Without SCENARIO.toml it runs the source tree's\n"
      "datasets/ds1.toml, ds2.toml and ds3.toml with\n"
      "N samples each (the mix of the three paper datasets). samples_per_s is wall rate\n"
      "over all threads; the per-stage rates are samples per second of one thread's\n"
      "time in that stage.");
  p.positional("SCENARIO.toml",
               "scenario file (default: datasets/ds1.toml, ds2, ds3 of the source tree)", false);
  p.option("threads", "T", "OpenMP threads, 0 = all cores", "0");
  p.option("samples", "N", "samples per scenario (episodes of 500: use >= 500 * threads)", "1000");
  p.format_option();
  p.option("set", "KEY=VALUE", "override a scenario key", std::nullopt, true);
  if (!p.parse(args)) return 0;
  const std::string format = p.format();
  const int threads = apply_threads(p);
  const auto samples = p.get_int("samples", 1, 10'000'000);

  std::vector<config::Config> cfgs;
  std::vector<std::string> overrides = p.all("set");
  overrides.push_back("dataset.samples=" + std::to_string(samples));
  if (p.has("SCENARIO.toml")) {
    cfgs.push_back(config::Config::load(p.get("SCENARIO.toml"), overrides));
  } else {
    for (const auto& file : generate::paper_scenarios())
      cfgs.push_back(config::Config::load(file, overrides));
  }
  const generate::BenchResult b = generate::bench_generate(cfgs, threads);
  const generate::StageTimes& stages = b.stages;
  const double wall = b.wall_s;
  const std::string& names = b.scenarios;
  const double n = static_cast<double>(stages.samples);
  auto rate = [n](double s) { return s > 0 ? n / s : 0.0; };
  if (format == "json") {
    const nlohmann::ordered_json j = {{"bench", "generate"},
                                      {"scenarios", names},
                                      {"threads", threads},
                                      {"samples", stages.samples},
                                      {"wall_s", wall},
                                      {"samples_per_s", rate(wall)},
                                      {"sim_samples_per_s", rate(stages.sim_s)},
                                      {"render_samples_per_s", rate(stages.render_s)},
                                      {"flow_samples_per_s", rate(stages.flow_s)},
                                      {"label_samples_per_s", rate(stages.label_s)},
                                      {"write_samples_per_s", rate(stages.write_s)}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("bench generate: %s, %d threads, %.0f samples in %.2f s\n", names.c_str(), threads,
                n, wall);
    std::printf("  overall %10.1f samples/s (wall)\n", rate(wall));
    std::printf("  sim     %10.1f samples/s per thread (%.2f s)\n", rate(stages.sim_s),
                stages.sim_s);
    std::printf("  render  %10.1f samples/s per thread (%.2f s)\n", rate(stages.render_s),
                stages.render_s);
    std::printf("  flow    %10.1f samples/s per thread (%.2f s)\n", rate(stages.flow_s),
                stages.flow_s);
    std::printf("  label   %10.1f samples/s per thread (%.2f s)\n", rate(stages.label_s),
                stages.label_s);
    std::printf("  write   %10.1f samples/s (%.2f s, serialised)\n", rate(stages.write_s),
                stages.write_s);
    std::printf("  -> 75,000 samples would take %.1f min at this rate\n",
                75000.0 / rate(wall) / 60.0);
  }
  return 0;
}

Registrar reg{{"bench generate", "time dataset generation per stage", run_bench_generate}};

}  // namespace
}  // namespace efference::cli
