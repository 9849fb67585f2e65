#include <cstdio>
#include <filesystem>

#include "cli/args.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "core/stop.hpp"
#include "generate/pipeline.hpp"

namespace efference::cli {
namespace {

int run_generate(const Args& args) {
  ArgParser p("efference generate SCENARIO.toml --out FILE.h5 [options]",
              "Simulates the scenario (datasets/ds1.toml, ds2.toml, ds3.toml) and writes one HDF5\n"
              "dataset (schema: datasets/SCHEMA.md). Episodes run in parallel; the file is\n"
              "byte-identical for any --threads. The file appears only when complete (written\n"
              "as FILE.h5.tmp.<pid>.<random>.<pid namespace>.<host>, renamed at the end); a\n"
              "killed run leaves at most that temporary, which may be deleted. Rerunning\n"
              "restarts from scratch (no resume).");
  p.positional("SCENARIO.toml", "scenario file");
  p.option("out", "FILE.h5", "output dataset");
  p.option("samples", "N", "number of samples (overrides dataset.samples)");
  p.option("seed", "S", "job seed (overrides dataset.seed)");
  p.option("threads", "T", "OpenMP threads, 0 = all cores", "0");
  p.option("set", "KEY=VALUE", "override any key of the scenario file", std::nullopt, true);
  p.flag("quiet", "no progress output");
  if (!p.parse(args)) return 0;
  if (!p.has("out")) throw UsageError("missing --out FILE.h5 (see --help)");
  std::error_code ec;
  if (std::filesystem::equivalent(p.get("out"), p.get("SCENARIO.toml"), ec))
    throw UsageError("--out " + p.get("out") + " is the scenario file itself; name another file");
  if (std::filesystem::is_directory(p.get("out"), ec))
    throw UsageError("--out " + p.get("out") +
                     " is a directory; name the dataset file to write (FILE.h5)");
  const int threads = apply_threads(p);
  std::vector<std::string> overrides = p.all("set");
  if (p.has("samples"))
    overrides.push_back("dataset.samples=" + std::to_string(p.get_int("samples", 1, 100'000'000)));
  if (p.has("seed"))
    overrides.push_back("dataset.seed=" +
                        std::to_string(p.get_int("seed", 0, 9'223'372'036'854'775'807LL)));
  const config::Config cfg = config::Config::load(p.get("SCENARIO.toml"), overrides);
  const generate::Scenario job =
      generate::load_scenario(cfg);  // unknown keys fail here, before work

  install_stop_handler();  // SIGTERM: the temporary is removed, exit 75
  generate::RunOptions opt;
  opt.threads = threads;
  opt.quiet = p.flag_set("quiet");
  const generate::RunResult r = generate::generate_dataset(job, p.get("out"), opt);
  if (!opt.quiet)
    std::fprintf(stderr, "wrote %s: %s, %lld samples in %.1f s (%.1f samples/s, %d threads)\n",
                 p.get("out").c_str(), generate::scenario_name(job).c_str(),
                 static_cast<long long>(r.samples), r.wall_s,
                 static_cast<double>(r.samples) / r.wall_s, threads);
  if (r.ode_messages > 0)
    std::fprintf(stderr,
                 "note: ODE reported %llu non-fatal solver messages (in those steps the LCP "
                 "solver stopped early; the run stays deterministic). First: %s\n",
                 static_cast<unsigned long long>(r.ode_messages), r.first_ode_message.c_str());
  return 0;
}

Registrar reg{{"generate", "simulate a scenario and write its HDF5 dataset", run_generate}};

}  // namespace
}  // namespace efference::cli
