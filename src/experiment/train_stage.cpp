#include "experiment/train_stage.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <utility>

#include "core/atomic_file.hpp"
#include "metrics/metrics.hpp"
#include "report/run_record.hpp"
#include "train/preflight.hpp"

namespace efference::experiment {

std::string provenance(const std::string& config_hash, std::uint64_t seed,
                       const std::string& canonical) {
  return report::job_record_text(config_hash, seed, canonical);
}

std::vector<train::RunResult> train_stage(const train::TrainJob& job,
                                          const attenuate::DetectSettings& detect,
                                          train::JobOptions opts,
                                          const std::filesystem::path& provenance_file,
                                          const std::string& provenance_text) {
  train::preflight(job, opts);
  opts.mask_threshold = detect.threshold;
  // One detection per test set, each holding its images, keyed by the experiment the set
  // reports as: the hook runs the one of the set the loop is at.
  std::vector<std::unique_ptr<attenuate::DetectionStage>> detections;
  std::map<int, std::function<void(int, train::EpochEnd&)>> hooks;
  if (detect.enabled) {
    std::vector<std::pair<int, std::filesystem::path>> sets{{job.experiment, job.test}};
    for (const train::AlsoTest& a : job.also_tests) sets.emplace_back(a.experiment, a.test);
    for (const auto& [experiment, test] : sets) {
      const auto& d = detections.emplace_back(attenuate::make_detection_stage(detect, test));
      if (!opts.quiet) std::fprintf(stderr, "detect: %s\n", d->describe().c_str());
      opts.hook_progress += d->progress_units(job.model);
      hooks[experiment] = d->hook();
    }
  }
  // Recorded once the data has passed the reader's checks too (a value out of range is
  // found only when the samples are read), so a refused job keeps the earlier record.
  opts.on_data_checked = [&] { write_file_atomic(provenance_file, provenance_text); };
  std::function<void(int, train::EpochEnd&)> hook;
  if (!hooks.empty()) hook = [&](int rep, train::EpochEnd& e) { hooks.at(e.experiment)(rep, e); };
  return train::run_job(job, opts, hook);
}

void print_run_summary(const std::vector<train::RunResult>& results, const train::TrainJob& job,
                       const train::JobOptions& opts) {
  std::size_t dead = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    // The job's own experiment; the rows of its further test sets follow the same runs.
    std::vector<metrics::MetricRow> rows;
    for (const auto& r : results[i].loop.metrics)
      if (r.experiment == std::to_string(job.experiment)) rows.push_back(r);
    const int run = static_cast<int>(i) + opts.first_rep;
    const auto phase_dead = metrics::dead_runs(rows);
    const bool ends_dead =
        !rows.empty() && std::any_of(phase_dead.begin(), phase_dead.end(),
                                     [&](const auto& d) { return d.phase == rows.back().phase; });
    dead += ends_dead;
    const double val = metrics::last_value(rows, "val_loss", NAN);
    const double active = metrics::last_value(rows, "main_active", 1);
    if (!opts.quiet && !std::isnan(val))
      std::fprintf(stderr,
                   "run %d: final val_loss %.6g, output active on %.1f%% of pixels%s (%s)\n", run,
                   val, 100 * active, ends_dead ? ", dead" : "",
                   train::run_dir(opts.out, job.experiment, run).c_str());
  }
  if (dead > 0)
    std::fprintf(stderr,
                 "note: %zu of %zu runs end with a dead output (predicts no flow anywhere; "
                 "docs/model.md, \"Learning on DS1\")\n",
                 dead, results.size());
}

}  // namespace efference::experiment
