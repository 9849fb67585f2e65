// efference run JOB.toml --out DIR: an experiment job end to end (src/experiment/runner.hpp).
#include <cstdio>

#include "cli/args.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "experiment/runner.hpp"
#include "experiment/sweep_runner.hpp"
#include "report/run_record.hpp"

namespace efference::cli {
namespace {

int run_sweep_command(const experiment::SweepRunOptions& so, bool list) {
  if (list) {
    const experiment::Sweep s = experiment::plan_sweep(so);
    for (const experiment::SweepVariant& v : s.variants)
      std::printf(
          "%s\t%s\t%s\t%s\t%s\n", v.name.c_str(), v.detection_only() ? "detection-only" : "trained",
          v.detection_only() ? s.variants[static_cast<std::size_t>(v.parent)].name.c_str() : "-",
          v.config_hash.c_str(), v.training_hash.c_str());
    return 0;
  }
  const experiment::SweepSummary s = experiment::run_sweep(so);
  if (!so.run.quiet)
    std::fprintf(stderr,
                 "run: sweep of %zu variants under %s: %d trained, %d recounted from their "
                 "parent's weights, %d already complete (%s)\n",
                 s.sweep.variants.size(), so.run.out.c_str(), s.trained, s.recounted, s.skipped,
                 (so.run.out / report::kSweepFile).c_str());
  return 0;
}

int run_run(const Args& args) {
  ArgParser p("efference run JOB.toml --out DIR [options]",
              "Runs an experiment job (jobs/exp1.toml .. exp7.toml; keys in\n"
              "src/experiment/job.hpp): generates the datasets it names that are not in\n"
              "--data yet, trains every run with attenuation and marker detection after\n"
              "every epoch, writes DIR/metrics.csv and the paper's statistics under\n"
              "DIR/analysis/tables/. --resume continues a killed job; the result is the same\n"
              "bytes as an uninterrupted run.\n"
              "A job with a [sweep] table (src/experiment/sweep.hpp) runs each of its variants\n"
              "into DIR/<variant>/ (DIR/sweep.csv lists them); a variant that changes only\n"
              "[detect] keys is recounted from the weights of the one that trained, not trained\n"
              "again.");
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
  p.flag("keep-epochs",
         "keep every epoch's weights (RUN/epochs/, ~2 MB each), so that `efference detect` "
         "recounts every epoch, not only the last");
  p.option("set", "KEY=VALUE", "override a key of the job file", std::nullopt, true);
  p.option("variant", "NAME",
           "a job with [sweep]: this variant only (an array task's, with --stage train)");
  p.flag("list-variants",
         "a job with [sweep]: print its variants (name, trained or detection-only, the variant "
         "it recounts, config hash, training hash) and exit");
  p.flag("quiet", "no progress output");
  if (!p.parse(args)) return 0;
  experiment::RunOptions o;
  o.stage = experiment::parse_stage(p.get("stage"));
  // The generate stage writes only datasets, under --data.
  if (!p.has("out") && o.stage != experiment::Stage::Generate && !p.flag_set("list-variants"))
    throw UsageError("missing --out DIR (see --help)");
  o.threads = apply_threads(p);
  if (p.has("out")) {
    check_output_path(p.get("out"), {});
    o.out = p.get("out");
  }
  o.resume = p.flag_set("resume");
  o.quiet = p.flag_set("quiet");
  o.keep_epochs = p.flag_set("keep-epochs");
  if (p.has("runs")) o.runs = p.get("runs");
  if (p.has("reps")) o.reps = static_cast<int>(p.get_int("reps", 1, 10000));
  std::optional<std::int64_t> samples;
  if (p.has("samples")) samples = p.get_int("samples", 1, 100'000'000);
  std::optional<std::int64_t> test_samples;
  if (p.has("test-samples")) test_samples = p.get_int("test-samples", 20, 100'000'000);
  const config::Config cfg = config::Config::load(p.get("JOB.toml"), p.all("set"));
  if (experiment::has_sweep(cfg)) {
    experiment::SweepRunOptions so;
    so.job_file = p.get("JOB.toml");
    so.overrides = p.all("set");
    so.data_dir = p.get("data");
    so.samples = samples;
    so.test_samples = test_samples;
    if (p.has("variant")) so.variant = p.get("variant");
    so.run = o;
    return run_sweep_command(so, p.flag_set("list-variants"));
  }
  if (p.has("variant") || p.flag_set("list-variants"))
    throw UsageError(p.get("JOB.toml") + ": --variant and --list-variants need a [sweep] table");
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
