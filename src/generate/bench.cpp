#include "generate/bench.hpp"

#include <unistd.h>

#include "generate/pipeline.hpp"
#include "generate/scenario.hpp"

namespace efference::generate {

std::vector<std::filesystem::path> paper_scenarios() {
  const std::filesystem::path dir = EFFERENCE_DATASETS_DIR;
  return {dir / "ds1.toml", dir / "ds2.toml", dir / "ds3.toml"};
}

BenchResult bench_generate(const std::vector<config::Config>& scenarios, int threads) {
  const auto tmp = std::filesystem::temp_directory_path() /
                   ("efference-bench-generate-" + std::to_string(::getpid()) + ".h5");
  BenchResult b;
  for (const config::Config& cfg : scenarios) {
    const Scenario job = load_scenario(cfg);
    RunOptions opt;
    opt.threads = threads;
    opt.quiet = true;
    const RunResult r = generate_dataset(job, tmp, opt);
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    b.stages.add(r.stages);
    b.wall_s += r.wall_s;
    if (!b.scenarios.empty()) b.scenarios.push_back(',');
    b.scenarios.append(scenario_name(job));
  }
  return b;
}

}  // namespace efference::generate
