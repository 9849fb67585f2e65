// efference run JOB.toml --out DIR: an experiment job end to end (src/experiment/runner.hpp).
#include <cstdio>

#include "cli/args.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "experiment/runner.hpp"

namespace efference::cli {
namespace {

int run_run(const Args& args) {
  ArgParser p("efference run JOB.toml --out DIR [options]",
              "Runs an experiment job (jobs/exp1.toml .. exp7.toml; keys in\n"
              "src/experiment/job.hpp): generates the datasets it names that are not in\n"
              "--data yet, trains every run with attenuation and marker detection after\n"
              "every epoch, writes DIR/metrics.csv and the paper's statistics under\n"
              "DIR/analysis/tables/. --resume continues a killed job; the result is the same\n"
              "bytes as an uninterrupted run.");
  p.positional("JOB.toml", "experiment job file");
  p.option("out", "DIR", "output directory (not needed with --stage generate)");
  p.option("data", "DIR", "where datasets are kept, as <name>-<config hash>.h5", "data");
  p.option("samples", "N", "samples of every dataset (overrides the job and scenarios)");
  p.option("test-samples", "N",
           "collection size of the datasets the job only tests on (only their last 5%, the test "
           "set, is generated); overrides --samples for those. Leave it to --samples to "
           "test on the same arm movements as the training collection's test part");
  p.option("reps", "N", "runs (overrides [run] reps)");
  p.option("runs", "A:B",
           "train only runs A..B-1 (one array task's slice); the merge and the "
           "statistics are then left to --stage analyse");
  p.option("stage", "S",
           "all, or one stage: generate (datasets only), train (datasets must "
           "exist), analyse (merge the finished runs, statistics)",
           "all");
  p.option("threads", "T", "OpenMP threads, 0 = all cores", "0");
  p.flag("resume", "continue the runs from their checkpoints where present");
  p.option("set", "KEY=VALUE", "override a key of the job file", std::nullopt, true);
  p.flag("quiet", "no progress output");
  if (!p.parse(args)) return 0;
  experiment::RunOptions o;
  o.stage = experiment::parse_stage(p.get("stage"));
  // The generate stage writes only datasets, under --data.
  if (!p.has("out") && o.stage != experiment::Stage::Generate)
    throw UsageError("missing --out DIR (see --help)");
  o.threads = apply_threads(p);
  if (p.has("out")) {
    check_output_path(p.get("out"), {});
    o.out = p.get("out");
  }
  o.resume = p.flag_set("resume");
  o.quiet = p.flag_set("quiet");
  if (p.has("runs")) o.runs = p.get("runs");
  if (p.has("reps")) o.reps = static_cast<int>(p.get_int("reps", 1, 10000));
  std::optional<std::int64_t> samples;
  if (p.has("samples")) samples = p.get_int("samples", 1, 100'000'000);
  std::optional<std::int64_t> test_samples;
  if (p.has("test-samples")) test_samples = p.get_int("test-samples", 20, 100'000'000);
  const config::Config cfg = config::Config::load(p.get("JOB.toml"), p.all("set"));
  const experiment::ExperimentJob job =
      experiment::read_experiment_job(cfg, p.get("data"), samples, test_samples);
  const experiment::RunSummary s = experiment::run_experiment(job, o);
  if (!o.quiet) {
    if (o.stage == experiment::Stage::Generate)
      std::fprintf(stderr, "run: %d datasets generated, %d reused, under %s\n", s.generated,
                   s.reused, p.get("data").c_str());
    else
      std::fprintf(stderr, "run: %d datasets generated, %d reused; %d of %d runs trained; %s\n",
                   s.generated, s.reused, s.trained, s.reps,
                   s.analysed ? (s.metrics.string() + ", " + s.tables.string()).c_str()
                              : "not analysed (--stage analyse merges and analyses)");
  }
  return 0;
}

Registrar reg{{"run", "an experiment job end to end: datasets, training with detection, statistics",
               run_run}};

}  // namespace
}  // namespace efference::cli
