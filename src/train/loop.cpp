#include "train/loop.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "core/huge_pages.hpp"
#include "core/output_dir.hpp"
#include "core/rng.hpp"
#include "core/stop.hpp"
#include "train/checkpoint.hpp"

namespace efference::train {

namespace {

struct Position {
  int phase = 0, epoch = 0;
};

// Restores model and optimizer; returns where to continue.
Position restore(const RunSpec& spec, const DataView& data, LoopModel& model, Adam& adam,
                 std::vector<MetricRow>& rows) {
  const auto path = spec.out_dir / kCheckpointFile;
  const Checkpoint c = read_checkpoint(path);
  const std::string where = "checkpoint " + path.string() + ": ";
  if (c.config_hash != spec.config_hash)
    throw InputError(where + "written for another configuration (config hash " + c.config_hash +
                     ", this job " + spec.config_hash + "); use another --out or drop --resume");
  if (c.run_seed != spec.seed || c.experiment != spec.experiment || c.run != spec.run)
    throw InputError(where + "belongs to experiment " + std::to_string(c.experiment) + " run " +
                     std::to_string(c.run) + " with another seed");
  auto params = model.params();
  if (c.layout_hash != model.layout_hash() || c.params.size() != params.size())
    throw InputError(where + "holds another model architecture (" +
                     std::to_string(c.params.size()) + " parameters, model has " +
                     std::to_string(params.size()) + ")");
  if (c.lr != spec.adam.lr || c.beta1 != spec.adam.beta1 || c.beta2 != spec.adam.beta2 ||
      c.eps != spec.adam.eps)
    throw InputError(where + "was written with other Adam settings");
  const int phases = static_cast<int>(data.phases.size());
  if (c.phase < 0 || c.phase >= phases || c.epoch < 0 || c.epoch >= spec.epochs)
    throw InputError(where + "position phase " + std::to_string(c.phase) + " epoch " +
                     std::to_string(c.epoch) + " lies outside this job's " +
                     std::to_string(phases) + " phases x " + std::to_string(spec.epochs) +
                     " epochs");
  std::copy(c.params.begin(), c.params.end(), params.begin());
  adam.set_state(c.adam_step, c.m, c.v);
  rows = c.metrics;
  // The checkpoint is the record; a metrics.csv of an interrupted save may lag behind it.
  metrics::write_csv(spec.out_dir / kMetricsFile, rows);
  Position next{c.phase, c.epoch + 1};
  if (next.epoch == spec.epochs) next = {c.phase + 1, 0};
  return next;
}

std::string run_name(const RunSpec& spec) {
  return "exp " + std::to_string(spec.experiment) + " run " + std::to_string(spec.run);
}

std::string kept(const RunSpec& spec, bool files) {
  const auto path = spec.out_dir / kCheckpointFile;
  std::error_code ec;
  if (!files) return "nothing was written";
  if (!std::filesystem::exists(path, ec)) return "no epoch had completed, so it has no checkpoint";
  return "its last good checkpoint is kept (" + path.string() + ")";
}

// Checkpoint first, then metrics.csv: a failure in between (disk full) leaves a metrics
// file one epoch behind, which restore() rewrites from the checkpoint, never one ahead of
// the checkpoint that a resume continues from.
void save(const RunSpec& spec, LoopModel& model, const Adam& adam, Position done,
          const std::vector<MetricRow>& rows) {
  Checkpoint c;
  c.config_hash = spec.config_hash;
  c.run_seed = spec.seed;
  c.layout_hash = model.layout_hash();
  c.experiment = spec.experiment;
  c.run = spec.run;
  c.phase = done.phase;
  c.epoch = done.epoch;
  c.adam_step = adam.steps();
  c.lr = spec.adam.lr;
  c.beta1 = spec.adam.beta1;
  c.beta2 = spec.adam.beta2;
  c.eps = spec.adam.eps;
  const auto p = model.params();
  c.params.assign(p.begin(), p.end());
  c.m.assign(adam.m().begin(), adam.m().end());
  c.v.assign(adam.v().begin(), adam.v().end());
  c.metrics = rows;
  write_checkpoint(spec.out_dir / kCheckpointFile, c);
  metrics::write_csv(spec.out_dir / kMetricsFile, rows);
  if (spec.keep_epochs) {
    Checkpoint w = std::move(c);
    w.m.clear();
    w.v.clear();
    w.metrics.clear();
    const auto path = epoch_weights_path(spec.out_dir, done.phase, done.epoch);
    std::filesystem::create_directories(path.parent_path());
    write_checkpoint(path, w);
  }
}

}  // namespace

std::filesystem::path epoch_weights_path(const std::filesystem::path& run_dir, int phase,
                                         int epoch) {
  char name[32];
  std::snprintf(name, sizeof name, "p%d-e%02d.bin", phase, epoch);
  return run_dir / "epochs" / name;
}

EpochMetrics evaluate_test(const SampleSet& test, LoopModel& model, int batch, float mask_threshold,
                           double train_sum, std::int64_t train_count) {
  BatchBuffer buf(batch);
  double total = 0, main = 0;
  std::array<double, 3> aux{}, miw{};
  std::int64_t count = 0, active = 0, masked = 0, flow_masked = 0, both = 0;
  double self_se = 0, other_se = 0;
  std::int64_t self_px = 0, other_px = 0, self_masked = 0;
  // Fixed chunks in a fixed order: the double sums are the same every time.
  for (std::int64_t first = 0; first < test.count; first += batch) {
    const int k = static_cast<int>(std::min<std::int64_t>(batch, test.count - first));
    const nn::LossTerms t = model.evaluate(buf.range(test, first, k), mask_threshold);
    total += t.total;
    main += t.main_se;
    active += t.main_active;
    masked += t.main_masked;
    flow_masked += t.flow_masked;
    both += t.both_masked;
    self_se += t.self_se, other_se += t.other_se;
    self_px += t.self_pixels, other_px += t.other_pixels, self_masked += t.self_masked;
    for (int i = 0; i < 3; ++i) aux[i] += t.aux_se[i], miw[i] += t.miw_sum[i];
    count += t.count;
  }
  EpochMetrics m;
  const double px = static_cast<double>(kPixels);
  m.train_loss = train_sum / (static_cast<double>(train_count) * px);
  const double n = static_cast<double>(count);
  m.val_loss = total / (n * px);
  m.val_main = main / (n * px);
  m.main_active = static_cast<double>(active) / (n * px);
  m.main_masked = static_cast<double>(masked) / (n * px);
  const std::int64_t uni = masked + flow_masked - both;
  m.flow_iou = uni > 0 ? static_cast<double>(both) / static_cast<double>(uni) : 0.0;
  for (int i = 0; i < 3; ++i) m.val_aux[i] = aux[i] / (n * px), m.miw[i] = miw[i] / n;
  if (self_px > 0) {
    m.err_self = self_se / static_cast<double>(self_px);
    m.arm_iou =
        static_cast<double>(self_masked) / static_cast<double>(masked + self_px - self_masked);
  }
  if (other_px > 0) m.err_other = other_se / static_cast<double>(other_px);
  return m;
}

std::vector<MetricRow> epoch_rows(int experiment, int phase, int run, int epoch,
                                  const EpochMetrics& m) {
  const std::pair<const char*, double> values[] = {
      {"train_loss", m.train_loss},      {"val_loss", m.val_loss},
      {"val_main", m.val_main},          {"val_aux_visual", m.val_aux[0]},
      {"val_aux_proprio", m.val_aux[1]}, {"val_aux_motor", m.val_aux[2]},
      {"miw_visual", m.miw[0]},          {"miw_proprio", m.miw[1]},
      {"miw_motor", m.miw[2]},           {"main_active", m.main_active},
      {"main_masked", m.main_masked},    {"flow_iou", m.flow_iou}};
  std::vector<MetricRow> rows;
  for (const auto& [name, v] : values)
    rows.push_back({std::to_string(experiment), phase, run, epoch, metrics::kNoCondition, name, v});
  const std::pair<const char*, const std::optional<double>*> by_source[] = {
      {"err_self", &m.err_self}, {"err_other", &m.err_other}, {"arm_iou", &m.arm_iou}};
  for (const auto& [name, v] : by_source)
    if (v->has_value())
      rows.push_back(
          {std::to_string(experiment), phase, run, epoch, metrics::kNoCondition, name, **v});
  return rows;
}

namespace {

void check_inputs(const RunSpec& spec, const DataView& data) {
  if (spec.batch < 1 || spec.epochs < 1 || data.phases.empty() || !data.test ||
      data.test->count < 1)
    throw std::invalid_argument("run_loop: needs batch >= 1, epochs >= 1, phases and a test set");
  for (const SampleSet* s : data.phases)
    if (!s || s->count < 1) throw std::invalid_argument("run_loop: empty training set");
  for (const SampleSet* s : data.also_tests)
    if (!s || s->count < 1) throw std::invalid_argument("run_loop: empty test set");
  if (data.also_tests.size() != spec.also_experiments.size())
    throw std::invalid_argument("run_loop: one experiment per further test set");
  if (!(spec.replay >= 0 && spec.replay < 1))
    throw std::invalid_argument("run_loop: replay must lie in [0, 1)");
}

using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// One run's state across its epochs: the optimizer, the buffers, the progress line's split
// and the rows so far. Each member is one step of run_loop.
class Run {
 public:
  Run(const RunSpec& spec, const DataView& data, LoopModel& model,
      const std::function<void(LoopEpoch&)>& on_epoch, Progress* progress)
      : spec_(spec),
        data_(data),
        model_(model),
        on_epoch_(on_epoch),
        progress_(progress),
        params_(model.params()),
        adam_(params_.size(), spec.adam),
        hook_units_(on_epoch ? spec.hook_progress : 0),
        files_(!spec.out_dir.empty()),
        grads_(params_.size()),
        buf_(spec.batch) {}

  // Creates the run's directory, resumes from its checkpoint when asked, and counts the
  // epochs already done on the progress line. Returns where to continue.
  Position open() {
    if (!files_) return {};
    create_output_dir(spec_.out_dir, 2);  // OUT/expN/runRR: the last two are ours
    if (!spec_.resume || !std::filesystem::exists(spec_.out_dir / kCheckpointFile)) return {};
    const Position start = restore(spec_, data_, model_, adam_, result_.metrics);
    if (progress_) {
      std::uint64_t done = 0;
      for (int p = 0; p < start.phase && p < phases(); ++p)
        done += units(p) * static_cast<std::uint64_t>(spec_.epochs);
      if (start.phase < phases()) done += units(start.phase) * std::uint64_t(start.epoch);
      progress_->skip(done);
    }
    return start;
  }

  int phases() const { return static_cast<int>(data_.phases.size()); }

  void begin_epoch() {
    t_start_ = Clock::now();
    advanced_ = 0;
  }

  // Every batch of the epoch's order (the phase's set, replayed samples mixed in): one train
  // step and one Adam step each. Returns the summed training loss.
  double train_epoch(int phase, int epoch) {
    if (hook_share_ < 0) hook_share_ = double(hook_units_) / double(units(phase));
    const auto order = epoch_order(data_.phases, phase, spec_.replay, spec_.seed, epoch);
    const auto n = static_cast<std::int64_t>(order.size());
    double sum = 0;
    std::uint64_t b = 0;
    for (std::int64_t first = 0; first < n; first += spec_.batch, ++b) {
      const auto k = std::min<std::int64_t>(spec_.batch, n - first);
      const nn::Batch batch =
          buf_.gather(std::span(order).subspan(std::size_t(first), std::size_t(k)));
      const std::uint64_t seed =
          derive_seed(spec_.seed, "dropout", {std::uint64_t(phase), std::uint64_t(epoch), b});
      const nn::LossTerms t = model_.train_step(batch, seed, grads_);
      check_step(t.total, phase, epoch, b);
      adam_.step(params_, grads_);
      sum += t.total;
      advance_training(phase, first + k);
      throw_if_stop_requested(run_name(spec_) + " phase " + std::to_string(phase) + " epoch " +
                              std::to_string(epoch + 1));
    }
    t_tests_ = Clock::now();
    return sum;
  }

  // Each test set in turn: evaluation, its rows, the hook. The sets after the first are
  // other experiments' (RunSpec::also_experiments): their training is this one.
  std::vector<MetricRow> test_epoch(int phase, int epoch, double train_sum) {
    std::vector<MetricRow> all;
    eval_s_ = hook_s_ = 0;
    const std::int64_t trained = data_.phases[phase]->count;
    for (int i = 0; i < 1 + static_cast<int>(data_.also_tests.size()); ++i) {
      const SampleSet& test = i == 0 ? *data_.test : *data_.also_tests[i - 1];
      const int experiment = i == 0 ? spec_.experiment : spec_.also_experiments[i - 1];
      const auto t_eval = Clock::now();
      const EpochMetrics m =
          evaluate_test(test, model_, spec_.batch, spec_.mask_threshold, train_sum, trained);
      check_metrics(m, phase, epoch);
      auto rows = epoch_rows(experiment, phase, spec_.run, epoch, m);
      const auto t_hook = Clock::now();
      if (on_epoch_) {
        LoopEpoch end{phase, epoch, i, experiment, m, rows};
        on_epoch_(end);
      }
      eval_s_ += seconds(t_hook - t_eval);
      hook_s_ += seconds(Clock::now() - t_hook);
      all.insert(all.end(), rows.begin(), rows.end());
      if (i == 0) shown_ = m;
    }
    return all;
  }

  // The epoch's progress and timing, its rows kept, its checkpoint and metrics written.
  void finish_epoch(int phase, int epoch, const std::vector<MetricRow>& rows) {
    advance_to(units(phase));
    const auto t_end = Clock::now();
    result_.train_seconds += seconds(t_tests_ - t_start_);
    result_.eval_seconds += eval_s_;
    result_.hook_seconds += hook_s_;
    const double all_s = seconds(t_end - t_start_);
    if (hook_units_ > 0 && all_s > 0) hook_share_ = hook_s_ / all_s;
    result_.metrics.insert(result_.metrics.end(), rows.begin(), rows.end());
    ++result_.epochs_trained;
    if (files_) save(spec_, model_, adam_, {phase, epoch}, result_.metrics);
  }

  void log_epoch(int phase, int epoch) const {
    if (spec_.quiet) return;
    std::fprintf(stderr,
                 "exp %d run %d phase %d epoch %d/%d: loss %.6g val_loss %.6g "
                 "miw (%.3f %.3f %.3f) output active %.1f%%%s\n",
                 spec_.experiment, spec_.run, phase, epoch + 1, spec_.epochs, shown_.train_loss,
                 shown_.val_loss, shown_.miw[0], shown_.miw[1], shown_.miw[2],
                 100 * shown_.main_active,
                 shown_.main_active > 0 ? "" : " (dead: predicts no flow)");
  }

  LoopResult result() {
    result_.adam_steps = adam_.steps();
    return std::move(result_);
  }

 private:
  std::uint64_t units(int phase) const {
    return static_cast<std::uint64_t>(data_.phases[phase]->count) + hook_units_;
  }

  void advance_to(std::uint64_t to) {
    if (progress_ && to > advanced_) progress_->add(to - advanced_);
    advanced_ = std::max(advanced_, to);
  }

  // The training's share of the epoch's units, in proportion to the samples trained.
  void advance_training(int phase, std::int64_t trained) {
    if (hook_units_ == 0) return advance_to(static_cast<std::uint64_t>(trained));
    const double share = double(trained) / double(data_.phases[phase]->count);
    advance_to(static_cast<std::uint64_t>(
        std::floor(static_cast<double>(units(phase)) * (1 - hook_share_) * share)));
  }

  // A diverged run would train on and write nan metrics: stop it here, before the step
  // reaches the weights. Its checkpoint stays at the last complete epoch.
  void check_step(double loss, int phase, int epoch, std::uint64_t step) const {
    if (std::isfinite(loss)) return;
    throw InputError(run_name(spec_) + ": training diverged at phase " + std::to_string(phase) +
                     " epoch " + std::to_string(epoch + 1) + " step " + std::to_string(step + 1) +
                     " (loss " + std::to_string(loss) + "); " + kept(spec_, files_));
  }

  void check_metrics(const EpochMetrics& m, int phase, int epoch) const {
    for (double v : {m.train_loss, m.val_loss, m.miw[0], m.miw[1], m.miw[2]})
      if (!std::isfinite(v))
        throw InputError(run_name(spec_) + ": training diverged in phase " + std::to_string(phase) +
                         " epoch " + std::to_string(epoch + 1) +
                         " (non-finite metric on the test set); " + kept(spec_, files_));
  }

  const RunSpec& spec_;
  const DataView& data_;
  LoopModel& model_;
  const std::function<void(LoopEpoch&)>& on_epoch_;
  Progress* progress_;
  std::span<float> params_;
  Adam adam_;
  const std::uint64_t hook_units_;
  const bool files_;
  HugeVector<float> grads_;
  BatchBuffer buf_;
  LoopResult result_;
  double hook_share_ = -1;      // the hook's share of an epoch's time, as last measured
  std::uint64_t advanced_ = 0;  // of this epoch's units
  Clock::time_point t_start_, t_tests_;
  double eval_s_ = 0, hook_s_ = 0;
  EpochMetrics shown_;  // the first test set's, for the log line
};

}  // namespace

LoopResult run_loop(const RunSpec& spec, const DataView& data, LoopModel& model,
                    const std::function<void(LoopEpoch&)>& on_epoch, Progress* progress) {
  check_inputs(spec, data);
  Run run(spec, data, model, on_epoch, progress);
  const Position start = run.open();
  for (int phase = start.phase; phase < run.phases(); ++phase)
    for (int epoch = phase == start.phase ? start.epoch : 0; epoch < spec.epochs; ++epoch) {
      run.begin_epoch();
      const double train_sum = run.train_epoch(phase, epoch);
      const std::vector<MetricRow> rows = run.test_epoch(phase, epoch, train_sum);
      run.finish_epoch(phase, epoch, rows);
      run.log_epoch(phase, epoch);
    }
  return run.result();
}

}  // namespace efference::train
