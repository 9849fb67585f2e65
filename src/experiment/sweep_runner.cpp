#include "experiment/sweep_runner.hpp"

#include <chrono>
#include <cstdio>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "core/progress.hpp"
#include "experiment/job.hpp"
#include "experiment/redetect.hpp"
#include "report/output_set.hpp"
#include "report/report.hpp"
#include "report/run_record.hpp"

namespace efference::experiment {
namespace {

namespace fs = std::filesystem;

ExperimentJob variant_job(const SweepRunOptions& o, const std::vector<std::string>& settings) {
  return read_experiment_job(variant_config(o.job_file, o.overrides, settings), o.data_dir,
                             o.samples, o.test_samples);
}

// What a variant trains: its configuration without [detect], and its datasets.
std::string training_hash(const SweepRunOptions& o, const std::vector<std::string>& settings,
                          const ExperimentJob& job) {
  return data_config_hash(
      variant_config(o.job_file, o.overrides, settings).without("detect").canonical(),
      job.datasets);
}

// The [detect] settings of a variant, which it applies to its parent's configuration.
std::vector<std::string> detect_settings(const SweepVariant& v) {
  std::vector<std::string> out;
  for (const std::string& s : v.settings)
    if (s.rfind("detect.", 0) == 0) out.push_back(s);
  return out;
}

bool has_children(const Sweep& s, std::size_t i) {
  for (const SweepVariant& v : s.variants)
    if (v.parent == static_cast<int>(i)) return true;
  return false;
}

void recount(const SweepRunOptions& o, const Sweep& s, const SweepVariant& v) {
  const fs::path parent = o.run.out / s.variants[static_cast<std::size_t>(v.parent)].name;
  RedetectOptions r;
  r.job_dir = parent;
  r.out = o.run.out / v.name;
  r.overrides = detect_settings(v);
  r.every_epoch = true;
  r.quiet = o.run.quiet;
  const auto t0 = std::chrono::steady_clock::now();
  const RedetectResult res = redetect(r);
  const double recount_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (res.config_hash != v.config_hash)
    throw InputError((r.out / "job.toml").string() + ": recounted as configuration " +
                     res.config_hash + ", the sweep's variant is " + v.config_hash +
                     " (its parent's job.toml differs from the job file)");
  const auto t1 = std::chrono::steady_clock::now();
  const report::Analysis a = report::analyse(res.rows, {});
  report::write_analysis(a, res.rows, r.out / "analysis");
  const double analyse_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  // The recount's wall time beside a trained variant's stage times (its stages.csv).
  report::append_stage_times(
      r.out / report::stages_file_name(0, res.runs, false),
      {{"detect",
        "recount of " + std::to_string(res.runs) + " runs x " + std::to_string(res.epochs) +
            " epochs from " + r.job_dir.filename().string(),
        recount_s},
       {"analyse", "statistics", analyse_s}});
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool recounted_already(const SweepRunOptions& o, const SweepVariant& v) {
  const fs::path dir = o.run.out / v.name;
  return fs::exists(dir / "metrics.csv") && fs::exists(dir / "analysis") &&
         report::read_job_record(dir).config_hash == v.config_hash;
}

enum class Made { Nothing, Trained, Recounted };

// A variant's work for this call's stage: trains it (or generates its datasets, or merges
// and analyses it), or recounts it; counted in `sum`.
Made run_variant(const SweepRunOptions& o, const Sweep& s, std::size_t i, SweepSummary& sum) {
  const SweepVariant& v = s.variants[i];
  const std::string& parent =
      v.detection_only() ? s.variants[static_cast<std::size_t>(v.parent)].name : v.name;
  if (v.detection_only()) {
    if (!o.variant.empty() && o.run.stage == Stage::Train)
      throw UsageError("--variant " + v.name + ": detection-only (it recounts " + parent +
                       "); --stage analyse makes it");
    if (o.run.stage != Stage::All && o.run.stage != Stage::Analyse) return Made::Nothing;
    if (o.run.resume && recounted_already(o, v)) {
      ++sum.skipped;
      return Made::Nothing;
    }
    if (!o.run.quiet)
      std::fprintf(stderr, "sweep: variant %zu of %zu, %s: recounting %s's weights\n", i + 1,
                   s.variants.size(), v.name.c_str(), parent.c_str());
    recount(o, s, v);
    ++sum.recounted;
    return Made::Recounted;
  }
  if (!o.run.quiet)
    std::fprintf(stderr, "sweep: variant %zu of %zu, %s: training%s\n", i + 1, s.variants.size(),
                 v.name.c_str(),
                 has_children(s, i) ? " (every epoch's weights kept for its recounts)" : "");
  const bool generate = o.run.stage == Stage::Generate;
  RunOptions r = o.run;
  if (!generate) r.out = o.run.out / v.name;
  r.keep_epochs = o.run.keep_epochs || has_children(s, i);
  const RunSummary rs = run_experiment(variant_job(o, v.settings), r);
  const bool trained = rs.epochs > 0 || generate;
  (trained ? sum.trained : sum.skipped)++;
  return trained ? Made::Trained : Made::Nothing;
}

}  // namespace

std::string SweepPace::eta(int trainings, int recounts) const {
  const auto mean = [](const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  };
  if ((trainings > 0 && train_.empty()) || (recounts > 0 && recount_.empty()))
    return std::string("ETA ? (") +
           (train_.empty() && trainings > 0 ? "no training" : "no recount") + " timed yet)";
  double left = 0;
  if (trainings > 0) left += trainings * mean(train_);
  if (recounts > 0) left += recounts * mean(recount_);
  return "ETA " + format_duration(left);
}

Sweep plan_sweep(const SweepRunOptions& o) {
  const config::Config cfg = config::Config::load(o.job_file, o.overrides);
  return read_sweep(cfg, [&](const std::vector<std::string>& settings) {
    const ExperimentJob job = variant_job(o, settings);
    return VariantHashes{job.config_hash, training_hash(o, settings, job)};
  });
}

SweepSummary run_sweep(const SweepRunOptions& o) {
  SweepSummary sum;
  sum.sweep = plan_sweep(o);
  const Sweep& s = sum.sweep;
  bool named = o.variant.empty();
  for (const SweepVariant& v : s.variants) named |= v.name == o.variant;
  if (!named) throw UsageError("--variant " + o.variant + ": the sweep has no such variant");
  const bool generate = o.run.stage == Stage::Generate;
  // Array tasks share OUT; a whole sweep, and its analysis, own it.
  std::optional<OutputLock> lock;
  if (!generate) {
    const bool task = o.run.stage == Stage::Train;
    lock.emplace(o.run.out, task ? OutputLock::Mode::Shared : OutputLock::Mode::Exclusive,
                 "efference run (sweep)");
    write_file_atomic(o.run.out / report::kSweepFile, sweep_csv(s));
  }
  SweepPace pace;
  for (std::size_t i = 0; i < s.variants.size(); ++i) {
    const SweepVariant& v = s.variants[i];
    if (!o.variant.empty() && v.name != o.variant) continue;
    const auto t0 = std::chrono::steady_clock::now();
    const Made made = run_variant(o, s, i, sum);
    if (made == Made::Nothing) continue;
    pace.add(made == Made::Recounted, seconds_since(t0));
    if (!o.run.quiet) {
      int trainings = 0, recounts = 0;
      for (std::size_t k = i + 1; k < s.variants.size(); ++k)
        if (o.variant.empty()) (s.variants[k].detection_only() ? recounts : trainings)++;
      std::fprintf(stderr, "sweep: %s done in %s; %d trainings and %d recounts left, %s\n",
                   v.name.c_str(), format_duration(seconds_since(t0)).c_str(), trainings, recounts,
                   pace.eta(trainings, recounts).c_str());
    }
  }
  return sum;
}

}  // namespace efference::experiment
