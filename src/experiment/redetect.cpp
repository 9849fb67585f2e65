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
#include "train/checkpoint.hpp"
#include "train/job.hpp"
#include "train/loader.hpp"
#include "train/trainer.hpp"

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

// The epochs a run's weights are kept for: every epoch of every phase when its epochs/
// folder holds them (RunOptions::keep_epochs), else its checkpoint's, the last.
struct EpochWeights {
  int phase, epoch;
  fs::path file;
};

std::vector<EpochWeights> kept_epochs(const ExperimentJob& job, const fs::path& run,
                                      const train::Checkpoint& last, bool every_epoch) {
  const fs::path ckpt = run / train::kCheckpointFile;
  const fs::path folder = train::epoch_weights_path(run, 0, 0).parent_path();
  if (!fs::exists(folder)) {
    if (every_epoch)
      throw InputError(folder.string() +
                       ": missing; the run kept only its last epoch (train it "
                       "with --keep-epochs to recount every epoch)");
    return {{last.phase, last.epoch, ckpt}};
  }
  std::vector<EpochWeights> all;
  for (int p = 0; p < static_cast<int>(job.train.phases.size()); ++p)
    for (int e = 0; e < job.train.epochs; ++e) {
      const fs::path f = train::epoch_weights_path(run, p, e);
      if (!fs::exists(f))
        throw InputError(f.string() + ": missing, though the run keeps every epoch's weights " +
                         "(it was resumed with --keep-epochs after starting without?)");
      all.push_back({p, e, f});
    }
  return all;
}

double recorded_train_loss(const train::Checkpoint& c, const fs::path& run_dir, int phase,
                           int epoch) {
  for (const metrics::MetricRow& r : c.metrics)
    if (r.phase == phase && r.epoch == epoch && r.metric == "train_loss") return r.value;
  throw InputError((run_dir / train::kCheckpointFile).string() +
                   ": has no train_loss row of phase " + std::to_string(phase) + " epoch " +
                   std::to_string(epoch));
}

// The run's rows as training with the new settings writes them, for the epochs of `kept`:
// per epoch and test set, the trainer's rows (train_loss from the run's record, the rest
// measured again, as the threshold binarises main_masked, flow_iou and arm_iou) and then the
// detection's.
std::vector<metrics::MetricRow> run_rows(const ExperimentJob& job, const fs::path& run_dir, int rep,
                                         const std::vector<TestSet>& sets, bool every_epoch,
                                         int& epochs) {
  const train::Checkpoint last = train::read_checkpoint(run_dir / train::kCheckpointFile);
  if (last.phase + 1 != static_cast<int>(job.train.phases.size()) ||
      last.epoch + 1 != job.train.epochs)
    throw InputError((run_dir / train::kCheckpointFile).string() + ": the run stopped at phase " +
                     std::to_string(last.phase) + " epoch " + std::to_string(last.epoch) +
                     "; finish it (efference run --resume) before recounting");
  const train::RunSpec spec = train::run_spec(job.train, rep, {});
  nn::Model model(spec.model, 1);
  std::vector<metrics::MetricRow> rows;
  const std::vector<EpochWeights> kept = kept_epochs(job, run_dir, last, every_epoch);
  epochs = static_cast<int>(kept.size());
  for (const EpochWeights& w : kept) {
    const train::Checkpoint c = train::read_checkpoint(w.file);
    if (c.params.size() != model.num_params() || c.layout_hash != train::layout_hash(model))
      throw InputError(w.file.string() + ": holds another model than the job's");
    std::copy(c.params.begin(), c.params.end(), model.params().begin());
    const double train_loss = recorded_train_loss(last, run_dir, w.phase, w.epoch);
    for (const TestSet& t : sets) {
      train::EpochMetrics m =
          train::evaluate_epoch(model, t.samples, spec.batch, job.detect.threshold);
      m.train_loss = train_loss;
      const auto trainer = train::epoch_rows(t.experiment, w.phase, rep, w.epoch, m);
      rows.insert(rows.end(), trainer.begin(), trainer.end());
      const auto found = t.stage->rows(model, t.samples, t.experiment, w.phase, rep, w.epoch);
      rows.insert(rows.end(), found.begin(), found.end());
    }
  }
  return rows;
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
  std::vector<int> epochs(per_run.size(), 0);
#pragma omp parallel for schedule(dynamic, 1)
  for (int rep = 0; rep < r.runs; ++rep) {
    try {
      per_run[rep] = run_rows(job, train::run_dir(o.job_dir, job.train.experiment, rep), rep, sets,
                              o.every_epoch, epochs[rep]);
      if (!o.quiet) std::fprintf(stderr, "detect: run %d recounted\n", rep);
    } catch (const std::exception& e) {
      errors[rep] = e.what();
    }
  }
  for (const std::string& e : errors)
    if (!e.empty()) throw InputError(e);
  for (auto& rows : per_run) r.rows.insert(r.rows.end(), rows.begin(), rows.end());
  r.epochs = epochs.front();
  r.config_hash = job.config_hash;

  AtomicDir dir(o.out);
  metrics::write_csv(dir.temp_path() / "metrics.csv", r.rows);
  write_file_atomic(dir.temp_path() / "job.toml",
                    provenance(job.config_hash, job.train.seed, job.canonical) +
                        "\n# detect: recounted from the checkpoints of " + o.job_dir.string() +
                        "\n" + as_run_text(as_run_of(job.datasets, job.reps)));
  dir.commit();
  return r;
}

}  // namespace efference::experiment
