#include "experiment/runner.hpp"

#include <chrono>
#include <cstdio>
#include <optional>
#include <tuple>

#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "core/stop.hpp"
#include "core/version.hpp"
#include "data/dataset.hpp"
#include "experiment/as_run.hpp"
#include "experiment/train_stage.hpp"
#include "generate/pipeline.hpp"
#include "report/output_set.hpp"
#include "report/report.hpp"
#include "report/run_record.hpp"
#include "train/preflight.hpp"

namespace efference::experiment {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Generates the dataset unless its file exists with the same configuration; adds the
// generation's wall time (0 s for a reused file) to `times`.
bool ensure_dataset(const DatasetSpec& d, const RunOptions& o,
                    std::vector<report::StageTime>& times) {
  if (!std::filesystem::exists(d.file) && o.stage == Stage::Train)
    // Array tasks must not generate: they would all write the same file at once.
    throw InputError(d.file.string() + ": dataset '" + d.name +
                     "' is missing; run --stage generate first");
  if (std::filesystem::exists(d.file)) {
    const data::DatasetInfo info = data::read_info(d.file);
    if (info.config_hash != d.job.hash)
      throw InputError(d.file.string() + ": holds configuration " + info.config_hash +
                       ", the job asks for " + d.job.hash +
                       " (the name carries the hash: the file was renamed or edited); "
                       "delete it to regenerate");
    // Every stored chunk against its checksum: a file changed since it was written is
    // refused, naming the dataset, before any run reads it.
    data::verify_checksums(d.file);
    if (info.schema_version < 5)
      std::fprintf(stderr,
                   "note: %s has no checksums (schema version %d); delete it to regenerate it "
                   "with them\n",
                   d.file.c_str(), info.schema_version);
    if (!o.quiet)
      std::fprintf(stderr, "dataset %s: reusing %s (%lld samples)\n", d.name.c_str(),
                   d.file.c_str(), static_cast<long long>(info.samples));
    // The hash covers the configuration, not the code: a file from another build holds the
    // same scenario, but not necessarily the same bytes (contacts are chaotic).
    if (info.efference_version != efference_version())
      std::fprintf(stderr,
                   "warning: %s was written by %s, this is %s; delete it to regenerate the "
                   "data with this build\n",
                   d.file.c_str(), info.efference_version.c_str(), efference_version().c_str());
    times.push_back({"generate", d.name + " (reused)", 0});
    return false;
  }
  create_output_dir(d.file.parent_path().empty() ? "." : d.file.parent_path());
  generate::RunOptions g;
  g.threads = o.threads;
  g.quiet = o.quiet;
  const generate::RunResult r = generate::generate_dataset(d.job, d.file, g);
  if (!o.quiet)
    std::fprintf(stderr, "dataset %s: wrote %s (%lld samples in %.1f s)\n", d.name.c_str(),
                 d.file.c_str(), static_cast<long long>(r.samples), r.wall_s);
  times.push_back({"generate", d.name, r.wall_s});
  return true;
}

// The training stage's wall time, summed over the runs this call trained.
void add_train_times(const std::vector<train::RunResult>& results,
                     std::vector<report::StageTime>& times) {
  double steps = 0, eval = 0, detect = 0;
  for (const train::RunResult& r : results) {
    steps += r.loop.train_seconds;
    eval += r.loop.eval_seconds;
    detect += r.loop.hook_seconds;
  }
  const std::string runs =
      " (" + std::to_string(results.size()) + (results.size() == 1 ? " run)" : " runs)");
  times.push_back({"train", "training steps" + runs, steps});
  times.push_back({"train", "test-set evaluation" + runs, eval});
  times.push_back({"train", "detection" + runs, detect});
}

}  // namespace

Stage parse_stage(const std::string& s) {
  if (s == "all") return Stage::All;
  if (s == "generate") return Stage::Generate;
  if (s == "train") return Stage::Train;
  if (s == "analyse") return Stage::Analyse;
  throw UsageError("--stage: expected all, generate, train or analyse, got '" + s + "'");
}

RunSummary run_experiment(const ExperimentJob& job, const RunOptions& o) {
  RunSummary s;
  s.reps = o.reps > 0 ? o.reps : job.reps;
  train::JobOptions t;
  t.reps = s.reps;
  // Checked before any dataset is generated.
  if (!o.runs.empty()) std::tie(t.first_rep, t.last_rep) = train::parse_run_slice(o.runs, t.reps);
  t.threads = o.threads;
  t.out = o.out;
  t.resume = o.resume;
  t.quiet = o.quiet;
  t.keep_epochs = o.keep_epochs;
  install_stop_handler();
  // The generate stage writes only datasets (each atomically); the others own --out: array
  // tasks share it, each owning its runs.
  std::optional<OutputLock> lock;
  const bool slice = o.stage == Stage::Train && !o.runs.empty();
  if (o.stage != Stage::Generate) {
    lock.emplace(o.out, slice ? train::slice_runs(t) : std::vector<int>{}, "efference run");
  }
  s.metrics = o.out / train::kMetricsFile;
  s.tables = o.out / "analysis" / "tables";
  // Every call but a generate-only one (which does not own --out) adds its stages' times.
  const std::filesystem::path stages_file =
      o.out / report::stages_file_name(t.first_rep, t.last_rep, slice);
  std::vector<report::StageTime> times;
  const auto analyse = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    const auto rows = metrics::read_csv(s.metrics);
    const report::Analysis a = report::analyse(rows, {});
    report::write_analysis(a, rows, o.out / "analysis");
    if (!o.quiet) std::fputs(report::summary_text(a).c_str(), stderr);
    s.analysed = true;
    times.push_back({"analyse", "statistics", seconds_since(t0)});
  };
  if (o.stage == Stage::Analyse) {
    metrics::write_csv(s.metrics, train::collect_metrics(job.train, o.out, s.reps));
    analyse();
    report::append_stage_times(stages_file, times);
    return s;
  }
  {
    // The space every dataset still to be generated needs, before the first one starts.
    std::vector<const generate::Scenario*> missing;
    std::vector<std::filesystem::path> files;
    for (const DatasetSpec& d : job.datasets)
      if (!std::filesystem::exists(d.file)) {
        missing.push_back(&d.job);
        files.push_back(d.file);
      }
    if (o.stage != Stage::Train) generate::check_disk_space(missing, files);
  }
  for (const DatasetSpec& d : job.datasets)
    (ensure_dataset(d, o, times) ? s.generated : s.reused)++;
  if (o.stage == Stage::Generate) return s;

  // What ran, beside the job file's own text: the runs and the datasets' sizes as used.
  const AsRun as_run =
      as_run_of(job.datasets, s.reps, o.reps > 0 ? std::optional<int>(o.reps) : std::nullopt);
  const std::vector<train::RunResult> results =
      train_stage(job.train, job.detect, t, o.out / "job.toml",
                  provenance(job.config_hash, job.train.seed, job.canonical) + as_run_text(as_run));
  s.trained = static_cast<int>(results.size());
  for (const train::RunResult& r : results) s.epochs += r.loop.epochs_trained;
  add_train_times(results, times);
  // A slice leaves the merge and the statistics to --stage analyse.
  if (o.stage == Stage::All && s.trained == s.reps) analyse();
  report::append_stage_times(stages_file, times);
  return s;
}

}  // namespace efference::experiment
