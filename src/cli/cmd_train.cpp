#include <cstdio>
#include <tuple>

#include "attenuate/detection_stage.hpp"
#include "cli/args.hpp"
#include "config/config.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "core/stop.hpp"
#include "experiment/as_run.hpp"
#include "experiment/train_stage.hpp"
#include "metrics/metrics.hpp"
#include "train/job.hpp"
#include "train/preflight.hpp"

namespace efference::cli {
namespace {

int run_train(const Args& args) {
  ArgParser p("efference train JOB.toml --out DIR [options]",
              "Trains the forward model as the job's [train] table says (keys in\n"
              "src/train/job.hpp): --reps independently seeded runs, each writing\n"
              "DIR/exp<E>/run<RR>/{checkpoint.bin,metrics.csv} after every epoch, and\n"
              "DIR/metrics.csv (tidy rows of every run) at the end. --resume continues killed\n"
              "runs from their checkpoints and ends with the same bytes as an uninterrupted run.\n"
              "With a [detect] table (src/attenuate/detection_stage.hpp) every run attenuates\n"
              "frame t+1 with its prediction and counts the markers on its test set after\n"
              "every epoch (raw, MIW, WS0..WS5), as `markers` rows in the metrics.");
  p.positional("JOB.toml", "job file with a [train] table");
  p.option("out", "DIR", "output directory");
  p.option("reps", "N", "repetitions (runs 0..N-1)", "1");
  p.option("runs", "A:B",
           "train only runs A..B-1 of the --reps (a slice, e.g. one SLURM array "
           "task); DIR/metrics.csv is then written by --merge");
  p.flag("merge", "train nothing: merge the finished runs' metrics into DIR/metrics.csv");
  p.option("threads", "T", "OpenMP threads, 0 = all cores", "0");
  p.flag("resume", "continue from the runs' checkpoints where present");
  p.option("set", "KEY=VALUE", "override a key of the job file", std::nullopt, true);
  p.flag("quiet", "no progress output");
  if (!p.parse(args)) return 0;
  if (!p.has("out")) throw UsageError("missing --out DIR (see --help)");
  check_output_path(p.get("out"), {});
  train::JobOptions opt;
  opt.threads = apply_threads(p);
  opt.reps = static_cast<int>(p.get_int("reps", 1, 10000));
  if (p.has("runs"))
    std::tie(opt.first_rep, opt.last_rep) = train::parse_run_slice(p.get("runs"), opt.reps);
  opt.out = p.get("out");
  opt.resume = p.flag_set("resume");
  opt.quiet = p.flag_set("quiet");
  const config::Config cfg = config::Config::load(p.get("JOB.toml"), p.all("set"));
  const train::TrainJob job = train::read_train_job(cfg);
  const attenuate::DetectSettings detect = attenuate::read_detect_settings(cfg);
  cfg.finish();

  install_stop_handler();
  // Array tasks share the directory, each owning its runs; anything else owns it whole.
  const bool slice = p.has("runs") && !p.flag_set("merge");
  const OutputLock lock(opt.out, slice ? train::slice_runs(opt) : std::vector<int>{},
                        "efference train " + p.get("JOB.toml"));
  const std::string record = experiment::provenance(job.config_hash, job.seed, cfg.canonical()) +
                             experiment::as_run_text({opt.reps, std::nullopt, {}});
  const auto record_file = opt.out / "train_config.toml";
  if (p.flag_set("merge")) {
    const auto rows = train::collect_metrics(job, opt.out, opt.reps);
    write_file_atomic(record_file, record);
    metrics::write_csv(opt.out / train::kMetricsFile, rows);
    if (!opt.quiet)
      std::fprintf(stderr, "merged %d runs into %s\n", opt.reps,
                   (opt.out / train::kMetricsFile).c_str());
    return 0;
  }
  experiment::print_run_summary(experiment::train_stage(job, detect, opt, record_file, record), job,
                                opt);
  return 0;
}

Registrar reg{{"train", "train the forward model (repetitions, checkpoints, resume)", run_train}};

}  // namespace
}  // namespace efference::cli
