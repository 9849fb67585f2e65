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
Position restore(const LoopSpec& spec, const DataView& data, LoopModel& model, Adam& adam,
                 std::vector<MetricRow>& rows) {
  const auto path = spec.out_dir / kCheckpointFile;
  const Checkpoint c = read_checkpoint(path);
  const std::string where = "checkpoint " + path.string() + ": ";
  if (c.config_hash != spec.config_hash)
    throw InputError(where + "written for another configuration (config hash " + c.config_hash +
                     ", this job " + spec.config_hash + "); use another --out or drop --resume");
  if (c.run_seed != spec.run_seed || c.experiment != spec.experiment || c.run != spec.run)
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

std::string run_name(const LoopSpec& spec) {
  return "exp " + std::to_string(spec.experiment) + " run " + std::to_string(spec.run);
}

std::string kept(const LoopSpec& spec, bool files) {
  const auto path = spec.out_dir / kCheckpointFile;
  std::error_code ec;
  if (!files) return "nothing was written";
  if (!std::filesystem::exists(path, ec)) return "no epoch had completed, so it has no checkpoint";
  return "its last good checkpoint is kept (" + path.string() + ")";
}

// Checkpoint first, then metrics.csv: a failure in between (disk full) leaves a metrics
// file one epoch behind, which restore() rewrites from the checkpoint, never one ahead of
// the checkpoint that a resume continues from.
void save(const LoopSpec& spec, LoopModel& model, const Adam& adam, Position done,
          const std::vector<MetricRow>& rows) {
  Checkpoint c;
  c.config_hash = spec.config_hash;
  c.run_seed = spec.run_seed;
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
}

EpochMetrics evaluate_test(const LoopSpec& spec, const SampleSet& test, LoopModel& model,
                           BatchBuffer& buf, double train_sum, std::int64_t train_count) {
  double total = 0, main = 0;
  std::array<double, 3> aux{}, miw{};
  std::int64_t count = 0, active = 0, masked = 0, flow_masked = 0, both = 0;
  double self_se = 0, other_se = 0;
  std::int64_t self_px = 0, other_px = 0, self_masked = 0;
  // Fixed chunks in a fixed order: the double sums are the same every time.
  for (std::int64_t first = 0; first < test.count; first += spec.batch) {
    const int k = static_cast<int>(std::min<std::int64_t>(spec.batch, test.count - first));
    const nn::LossTerms t = model.evaluate(buf.range(test, first, k));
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

}  // namespace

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

LoopResult run_loop(const LoopSpec& spec, const DataView& data, LoopModel& model,
                    const std::function<void(LoopEpoch&)>& on_epoch, Progress* progress) {
  if (spec.batch < 1 || spec.epochs < 1 || data.phases.empty() || !data.test ||
      data.test->count < 1)
    throw std::invalid_argument("run_loop: needs batch >= 1, epochs >= 1, phases and a test set");
  for (const SampleSet* s : data.phases)
    if (!s || s->count < 1) throw std::invalid_argument("run_loop: empty training set");
  for (const SampleSet* s : data.also_tests)
    if (!s || s->count < 1) throw std::invalid_argument("run_loop: empty test set");
  if (data.also_tests.size() != spec.also_experiments.size())
    throw std::invalid_argument("run_loop: one experiment per further test set");
  const int tests = 1 + static_cast<int>(data.also_tests.size());
  auto params = model.params();
  Adam adam(params.size(), spec.adam);
  const std::uint64_t hook_units = on_epoch ? spec.hook_progress : 0;
  const auto epoch_units = [&](const SampleSet& s) {
    return static_cast<std::uint64_t>(s.count) + hook_units;
  };
  LoopResult result;
  Position start;
  const bool files = !spec.out_dir.empty();
  if (files) create_output_dir(spec.out_dir, 2);  // OUT/expN/runRR: the last two are ours
  if (files && spec.resume && std::filesystem::exists(spec.out_dir / kCheckpointFile)) {
    start = restore(spec, data, model, adam, result.metrics);
    // Count the epochs already done, so the ETA is for what remains.
    if (progress) {
      std::uint64_t done = 0;
      for (int p = 0; p < start.phase && p < static_cast<int>(data.phases.size()); ++p)
        done += epoch_units(*data.phases[p]) * static_cast<std::uint64_t>(spec.epochs);
      if (start.phase < static_cast<int>(data.phases.size()))
        done += epoch_units(*data.phases[start.phase]) * static_cast<std::uint64_t>(start.epoch);
      progress->add(done);
    }
  }
  // The hook's share of an epoch's time, as last measured (before that, of its units).
  double hook_share = -1;

  HugeVector<float> grads(params.size());
  BatchBuffer buf(spec.batch);
  const int phases = static_cast<int>(data.phases.size());
  for (int phase = start.phase; phase < phases; ++phase) {
    const SampleSet& train = *data.phases[phase];
    const std::uint64_t units = epoch_units(train);
    if (hook_share < 0) hook_share = static_cast<double>(hook_units) / static_cast<double>(units);
    for (int epoch = phase == start.phase ? start.epoch : 0; epoch < spec.epochs; ++epoch) {
      using clock = std::chrono::steady_clock;
      const auto t_start = clock::now();
      const auto seconds = [](auto d) { return std::chrono::duration<double>(d).count(); };
      std::vector<MetricRow> epoch_metrics;
      EpochMetrics shown;          // the first test set's, for the log line
      std::uint64_t advanced = 0;  // of this epoch's units
      const auto advance_to = [&](std::uint64_t to) {
        if (progress && to > advanced) progress->add(to - advanced);
        advanced = std::max(advanced, to);
      };
      const auto perm = epoch_permutation(train.count, spec.run_seed, phase, epoch);
      double train_sum = 0;
      std::uint64_t b = 0;
      for (std::int64_t first = 0; first < train.count; first += spec.batch, ++b) {
        const auto k = std::min<std::int64_t>(spec.batch, train.count - first);
        const nn::Batch batch = buf.gather(
            train,
            std::span(perm).subspan(static_cast<std::size_t>(first), static_cast<std::size_t>(k)));
        const std::uint64_t seed =
            derive_seed(spec.run_seed, "dropout",
                        {static_cast<std::uint64_t>(phase), static_cast<std::uint64_t>(epoch), b});
        const nn::LossTerms t = model.train_step(batch, seed, grads);
        // A diverged run would train on and write nan metrics: stop it here, before the step
        // reaches the weights. Its checkpoint stays at the last complete epoch.
        if (!std::isfinite(t.total))
          throw InputError(run_name(spec) + ": training diverged at phase " +
                           std::to_string(phase) + " epoch " + std::to_string(epoch + 1) +
                           " step " + std::to_string(b + 1) + " (loss " + std::to_string(t.total) +
                           "); " + kept(spec, files));
        adam.step(params, grads);
        train_sum += t.total;
        const auto trained = static_cast<double>(first + k) / static_cast<double>(train.count);
        advance_to(hook_units == 0 ? static_cast<std::uint64_t>(first + k)
                                   : static_cast<std::uint64_t>(std::floor(
                                         static_cast<double>(units) * (1 - hook_share) * trained)));
        throw_if_stop_requested(run_name(spec) + " phase " + std::to_string(phase) + " epoch " +
                                std::to_string(epoch + 1));
      }
      // Each test set in turn: evaluation, its rows, the hook. The sets after the first are
      // other experiments' (LoopSpec::also_experiments): their training is this one.
      const auto t_tests = clock::now();
      double eval_s = 0, hook_s = 0;
      for (int i = 0; i < tests; ++i) {
        const SampleSet& test = i == 0 ? *data.test : *data.also_tests[i - 1];
        const int experiment = i == 0 ? spec.experiment : spec.also_experiments[i - 1];
        const auto t_eval = clock::now();
        const EpochMetrics m = evaluate_test(spec, test, model, buf, train_sum, train.count);
        for (double v : {m.train_loss, m.val_loss, m.miw[0], m.miw[1], m.miw[2]})
          if (!std::isfinite(v))
            throw InputError(run_name(spec) + ": training diverged in phase " +
                             std::to_string(phase) + " epoch " + std::to_string(epoch + 1) +
                             " (non-finite metric on the test set); " + kept(spec, files));
        auto rows = epoch_rows(experiment, phase, spec.run, epoch, m);
        const auto t_hook = clock::now();
        if (on_epoch) {
          LoopEpoch end{phase, epoch, i, experiment, m, rows};
          on_epoch(end);
        }
        eval_s += seconds(t_hook - t_eval);
        hook_s += seconds(clock::now() - t_hook);
        epoch_metrics.insert(epoch_metrics.end(), rows.begin(), rows.end());
        if (i == 0) shown = m;
      }
      advance_to(units);
      const auto t_end = clock::now();
      result.train_seconds += seconds(t_tests - t_start);
      result.eval_seconds += eval_s;
      result.hook_seconds += hook_s;
      if (hook_units > 0) {
        const double all_s = seconds(t_end - t_start);
        if (all_s > 0) hook_share = hook_s / all_s;
      }
      result.metrics.insert(result.metrics.end(), epoch_metrics.begin(), epoch_metrics.end());
      ++result.epochs_trained;
      if (files) save(spec, model, adam, {phase, epoch}, result.metrics);
      if (!spec.quiet)
        std::fprintf(stderr,
                     "exp %d run %d phase %d epoch %d/%d: loss %.6g val_loss %.6g "
                     "miw (%.3f %.3f %.3f) output active %.1f%%%s\n",
                     spec.experiment, spec.run, phase, epoch + 1, spec.epochs, shown.train_loss,
                     shown.val_loss, shown.miw[0], shown.miw[1], shown.miw[2],
                     100 * shown.main_active,
                     shown.main_active > 0 ? "" : " (dead: predicts no flow)");
    }
  }
  result.adam_steps = adam.steps();
  return result;
}

}  // namespace efference::train
