// efference detect JOB_DIR --out DIR: a finished job's detection recounted from its saved
// models under new [detect] settings (src/experiment/redetect.hpp).
#include <chrono>
#include <cstdio>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "experiment/redetect.hpp"

namespace efference::cli {
namespace {

int run_detect(const Args& args) {
  ArgParser p(
      "efference detect JOB_DIR --out DIR [--set detect.KEY=VALUE ...]",
      "Recounts the markers of a finished `efference run` job from its saved models,\n"
      "without training: every run's weights after every epoch (a job run with\n"
      "--keep-epochs; otherwise its checkpoint, the last epoch) predict each of the job's\n"
      "test sets, and the evaluation, attenuation and detection run as after that epoch,\n"
      "with the job's [detect] table changed by --set (threshold, conditions, soft,\n"
      "soft_scale, schedules, switch_share). Writes DIR/metrics.csv (the rows training\n"
      "writes: the trainer's, markers per condition, each condition's main_masked, flow_iou,\n"
      "arm_iou, val_main; with every epoch kept, the bytes of training again with those\n"
      "settings) and DIR/job.toml.\n"
      "Run it where the job ran: its scenario files and datasets are found as the job's\n"
      "job.toml names them.");
  p.positional("JOB_DIR", "the job's --out of `efference run` (job.toml, exp<E>/run<RR>/)");
  p.option("out", "DIR", "output directory (replaced as a whole)");
  p.option("set", "KEY=VALUE", "a key of [detect], e.g. detect.threshold=0.002", std::nullopt,
           true);
  p.option("data", "DIR",
           "where the datasets are, for a job.toml without '# as run' lines (older records)",
           "data");
  p.option("samples", "N", "the job's --samples, for such a record");
  p.option("reps", "N", "the job's --reps, for such a record");
  p.option("threads", "T", "OpenMP threads (runs in parallel), 0 = all cores", "0");
  p.flag("quiet", "no per-run lines");
  if (!p.parse(args)) return 0;
  if (!p.has("out")) throw UsageError("missing --out DIR (see --help)");
  apply_threads(p);
  experiment::RedetectOptions o;
  o.job_dir = p.get("JOB_DIR");
  o.out = p.get("out");
  o.overrides = p.all("set");
  o.quiet = p.flag_set("quiet");
  o.data_dir = p.get("data");
  if (p.has("samples")) o.samples = p.get_int("samples", 1, 100'000'000);
  if (p.has("reps")) o.reps = static_cast<int>(p.get_int("reps", 1, 10000));
  const auto t0 = std::chrono::steady_clock::now();
  const experiment::RedetectResult r = experiment::redetect(o);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("detect: %d runs x %d epochs x %d test sets recounted in %.1f s: %s/metrics.csv\n",
              r.runs, r.epochs, r.test_sets, s, o.out.c_str());
  return 0;
}

Registrar reg{{"detect", "recount a finished job's markers from its saved models (new [detect])",
               run_detect}};

}  // namespace
}  // namespace efference::cli
