#include "experiment/redetect.hpp"

#include <omp.h>

#include <cstdio>
#include <memory>

#include "attenuate/detection_stage.hpp"
#include "config/config.hpp"
#include "core/atomic_dir.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "experiment/as_run.hpp"
#include "experiment/job.hpp"
#include "experiment/train_stage.hpp"
#include "train/evaluate.hpp"
#include "train/loader.hpp"

namespace efference::experiment {
namespace {

namespace fs = std::filesystem;

void check_overrides(const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides)
    if (o.rfind("detect.", 0) != 0)
      throw UsageError("--set " + o +
                       ": detect recounts with new [detect] keys only (detect.KEY=VALUE); "
                       "other keys change the training: run the job again");
}

// The job as it ran: its configuration with the new [detect] keys, its datasets at the
// files and sizes the record names (or, for an older record, those of --data and
// --samples).
ExperimentJob job_as_run(const RedetectOptions& o, const std::optional<AsRun>& as_run) {
  const fs::path record = o.job_dir / "job.toml";
  const config::Config cfg = config::Config::load(record, o.overrides);
  std::optional<std::int64_t> samples = o.samples, test_samples;
  fs::path data_dir = o.data_dir;
  if (as_run) {
    for (const AsRunDataset& d : as_run->datasets)
      (d.test_only ? test_samples : samples) = d.samples;
    if (!samples) samples = test_samples;
    if (!as_run->datasets.empty()) data_dir = as_run->datasets.front().file.parent_path();
  }
  ExperimentJob job = read_experiment_job(cfg, data_dir, samples, test_samples);
  if (as_run) job.reps = as_run->reps;
  if (!as_run && o.reps) job.reps = *o.reps;
  for (const DatasetSpec& d : job.datasets) {
    bool found = !as_run;
    if (as_run)
      for (const AsRunDataset& r : as_run->datasets) found |= r.name == d.name && r.file == d.file;
    if (!found)
      throw InputError(record.string() + ": dataset " + d.name + " would be " + d.file.string() +
                       ", which the record's '# as run' lines do not name (a scenario file changed "
                       "since the job ran?)");
    if (!fs::exists(d.file)) throw InputError(d.file.string() + ": the job's dataset is missing");
  }
  if (!job.detect.enabled)
    throw InputError(record.string() + ": the job has no [detect] table; nothing to recount");
  return job;
}

struct TestSet {
  int experiment;
  train::SampleSet samples;
  std::unique_ptr<attenuate::DetectionStage> stage;
};

std::vector<TestSet> test_sets(const ExperimentJob& job) {
  std::vector<std::pair<int, fs::path>> sets{{job.train.experiment, job.train.test}};
  for (const train::AlsoTest& a : job.train.also_tests) sets.emplace_back(a.experiment, a.test);
  std::vector<TestSet> out;
  for (const auto& [experiment, file] : sets) {
    TestSet t{experiment, train::load_part(file, train::Part::Test, true), nullptr};
    train::scale_inputs(t.samples, job.train.scaling);
    t.stage = attenuate::make_detection_stage(job.detect, file);
    out.push_back(std::move(t));
  }
  return out;
}

// The datasets as this call used them, for its job.toml.
AsRun used(const ExperimentJob& job) {
  AsRun a{job.reps, std::nullopt, {}};
  for (const DatasetSpec& d : job.datasets)
    a.datasets.push_back({d.name, d.file, d.job.dataset.samples, d.job.dataset.test_only});
  return a;
}

}  // namespace

RedetectResult redetect(const RedetectOptions& o) {
  check_overrides(o.overrides);
  check_output_path(o.out, {o.job_dir});
  const std::optional<AsRun> as_run = read_as_run(o.job_dir / "job.toml");
  const ExperimentJob job = job_as_run(o, as_run);
  const std::vector<TestSet> sets = test_sets(job);
  RedetectResult r;
  r.runs = job.reps;
  r.test_sets = static_cast<int>(sets.size());
  std::vector<std::vector<metrics::MetricRow>> per_run(static_cast<std::size_t>(r.runs));
  std::vector<std::string> errors(per_run.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (int rep = 0; rep < r.runs; ++rep) {
    try {
      const fs::path ckpt = train::run_dir(o.job_dir, job.train.experiment, rep) / "checkpoint.bin";
      train::SavedModel m = train::load_saved_model(ckpt);
      for (const TestSet& t : sets) {
        const auto rows = t.stage->rows(m.model, t.samples, t.experiment, m.phase, rep, m.epoch);
        per_run[rep].insert(per_run[rep].end(), rows.begin(), rows.end());
      }
      if (!o.quiet) std::fprintf(stderr, "detect: run %d recounted\n", rep);
    } catch (const std::exception& e) {
      errors[rep] = e.what();
    }
  }
  for (const std::string& e : errors)
    if (!e.empty()) throw InputError(e);
  for (auto& rows : per_run) r.rows.insert(r.rows.end(), rows.begin(), rows.end());

  AtomicDir dir(o.out);
  metrics::write_csv(dir.temp_path() / "metrics.csv", r.rows);
  write_file_atomic(dir.temp_path() / "job.toml",
                    provenance(job.config_hash, job.train.seed, job.canonical) +
                        "\n# detect: recounted from the checkpoints of " + o.job_dir.string() +
                        "\n" + as_run_text(used(job)));
  dir.commit();
  return r;
}

}  // namespace efference::experiment
