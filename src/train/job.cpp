#include "train/job.hpp"

#include <omp.h>

#include <cstdio>
#include <exception>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "core/version.hpp"
#include "train/checkpoint.hpp"

namespace efference::train {

namespace {

std::vector<std::filesystem::path> split_files(const std::string& entry) {
  std::vector<std::filesystem::path> out;
  std::stringstream ss(entry);
  std::string part;
  while (std::getline(ss, part, ',')) {
    const auto b = part.find_first_not_of(" \t");
    const auto e = part.find_last_not_of(" \t");
    if (b != std::string::npos) out.emplace_back(part.substr(b, e - b + 1));
  }
  return out;
}

// train.replay: a fraction in [0, 1), and > 0 only where some phase has something to replay.
// Phases naming the same files share one training set (TrainData::load).
double read_replay(const config::Config& t, const TrainJob& job) {
  const double f = t.get_double("replay", 0.0, -1e300, 1e300);
  const std::string key = t.where("replay") + ": key 'train.replay': ";
  if (f < 0 || f >= 1) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", f);
    throw ConfigError(key + "expected a fraction in [0, 1) of each epoch's samples, got " + got);
  }
  if (f == 0) return f;
  for (std::size_t p = 1; p < job.phases.size(); ++p)
    for (std::size_t q = 0; q < p; ++q)
      if (job.phases[q] != job.phases[p]) return f;
  const std::string why =
      job.phases.size() == 1 ? "a single phase" : "every phase on the same datasets";
  throw ConfigError(key + "nothing to replay (" + why +
                    " in train.phases); expected 0, or phases over different datasets");
}

}  // namespace

TrainJob read_train_job(const config::Config& cfg) {
  const config::Config t = cfg.table("train");
  TrainJob job;
  job.config_hash = cfg.hash_hex();
  job.experiment = static_cast<int>(t.get_int("experiment", 1, 0, 1000000));
  job.seed = static_cast<std::uint64_t>(t.get_int("seed", 1, 0, INT64_MAX));
  for (const auto& entry : t.get_strings("phases", {})) {
    auto files = split_files(entry);
    if (files.empty())
      throw ConfigError(t.where("phases") +
                        ": train.phases has an empty entry; expected a "
                        "dataset path or \"a.h5,b.h5\"");
    job.phases.push_back(std::move(files));
  }
  if (job.phases.empty())
    throw ConfigError(cfg.source_name() +
                      ": train.phases is missing or empty; expected a list "
                      "of training datasets, one per phase");
  job.test = t.require_string("test");
  for (const config::Config& a : t.table_array("also_test")) {
    AlsoTest x;
    if (!a.has("experiment"))
      throw ConfigError(a.where("") + ": train.also_test needs an experiment number");
    x.experiment = static_cast<int>(a.get_int("experiment", 0, 0, 1000000));
    bool taken = x.experiment == job.experiment;
    for (const AlsoTest& y : job.also_tests) taken = taken || y.experiment == x.experiment;
    if (taken)
      throw ConfigError(a.where("experiment") + ": experiment " + std::to_string(x.experiment) +
                        " is already this job's; each test set reports as its own experiment");
    x.test = a.require_string("test");
    job.also_tests.push_back(std::move(x));
  }
  job.epochs = static_cast<int>(t.get_int("epochs", 10, 1, 100000));
  job.batch = static_cast<int>(t.get_int("batch", 32, 1, 65536));
  job.replay = read_replay(t, job);
  job.adam.lr = t.get_double("lr", 1e-3, 1e-12, 10.0);
  job.adam.beta1 = t.get_double("beta1", 0.9, 0.0, 0.999999);
  job.adam.beta2 = t.get_double("beta2", 0.999, 0.0, 0.99999999);
  job.adam.eps = t.get_double("eps", 1e-7, 1e-30, 1.0);
  job.variant = t.get_string("variant", "paper", {"paper", "as-coded"});
  job.model = nn::ModelOptions::variant(job.variant);
  if (t.has("aux_decoder"))
    job.model.aux_decoder =
        t.get_string("aux_decoder", "shared", {"shared", "separate"}) == "shared"
            ? nn::AuxDecoder::Shared
            : nn::AuxDecoder::Separate;
  if (t.has("regulariser")) {
    const auto r = t.get_string("regulariser", "paper", {"paper", "as-coded", "none"});
    job.model.regulariser = r == "paper"      ? nn::Regulariser::Paper
                            : r == "as-coded" ? nn::Regulariser::AsCoded
                                              : nn::Regulariser::None;
  }
  if (t.has("aux_weight_gradient"))
    job.model.aux_weight_gradient = t.get_bool("aux_weight_gradient", true);
  if (t.has("custom_fusion_pass"))
    job.model.custom_fusion_pass = t.get_bool("custom_fusion_pass", false);
  // The remedy for the dying output (docs/model.md, "The dying output and its remedy").
  job.model.output = t.get_string("output", "relu", {"relu", "leaky"}) == "leaky"
                         ? nn::OutputActivation::Leaky
                         : nn::OutputActivation::Relu;
  job.model.output_slope = t.get_double("output_slope", 0.01, 1e-6, 1.0);
  job.model.output_init = t.get_double("output_init", 1.0, 1e-6, 1.0);
  job.scaling = parse_scaling(t.get_string(
      "scaling", job.variant == "paper" ? "limits" : "as-coded", {"limits", "as-coded"}));
  return job;
}

std::uint64_t run_seed(const TrainJob& job, int rep) {
  return derive_seed(job.seed, "run",
                     {static_cast<std::uint64_t>(job.experiment), static_cast<std::uint64_t>(rep)});
}

std::filesystem::path run_dir(const std::filesystem::path& out, int experiment, int rep) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "run%02d", rep);
  return out / ("exp" + std::to_string(experiment)) / buf;
}

RunSpec run_spec(const TrainJob& job, int rep, const std::filesystem::path& out) {
  RunSpec s;
  s.experiment = job.experiment;
  for (const AlsoTest& a : job.also_tests) s.also_experiments.push_back(a.experiment);
  s.run = rep;
  s.seed = run_seed(job, rep);
  s.model = job.model;
  s.epochs = job.epochs;
  s.batch = job.batch;
  s.replay = job.replay;
  s.adam = job.adam;
  s.out_dir = out.empty() ? out : run_dir(out, job.experiment, rep);
  s.config_hash = job.config_hash;
  return s;
}

std::vector<RunResult> run_job(const TrainJob& job, const JobOptions& opts,
                               const std::function<void(int, EpochEnd&)>& on_epoch) {
  if (opts.reps < 1) throw UsageError("--reps must be at least 1");
  const int first = opts.first_rep, last = opts.last_rep < 0 ? opts.reps : opts.last_rep;
  if (first < 0 || first >= last || last > opts.reps)
    throw UsageError("runs " + std::to_string(first) + ".." + std::to_string(last - 1) +
                     " are not a slice of runs 0.." + std::to_string(opts.reps - 1));
  const int count = last - first;
  const bool whole = first == 0 && last == opts.reps;
  // One copy of the data serves every run: it does not depend on the run seed.
  std::vector<std::filesystem::path> also;
  for (const AlsoTest& a : job.also_tests) also.push_back(a.test);
  const TrainData data = TrainData::load(job.phases, job.test, job.scaling, also);
  if (opts.on_data_checked) opts.on_data_checked();
  // Detection after every epoch is counted too, so the ETA includes it.
  const std::uint64_t hook_units = on_epoch ? opts.hook_progress : 0;
  std::uint64_t total = 0;
  for (const auto& p : data.view().phases)
    total += (static_cast<std::uint64_t>(p->count) + hook_units) *
             static_cast<std::uint64_t>(job.epochs);
  Progress progress("train exp " + std::to_string(job.experiment),
                    total * static_cast<std::uint64_t>(count), "samples", opts.quiet);

  // results[i] is run first + i.
  std::vector<RunResult> results(static_cast<std::size_t>(count));
  std::vector<std::exception_ptr> errors(results.size());
  auto one = [&](int rep) {
    try {
      RunSpec spec = run_spec(job, rep, opts.out);
      spec.resume = opts.resume;
      spec.quiet = opts.quiet;
      spec.hook_progress = hook_units;
      spec.mask_threshold = opts.mask_threshold;
      spec.keep_epochs = opts.keep_epochs;
      std::function<void(EpochEnd&)> hook;
      if (on_epoch) hook = [&](EpochEnd& e) { on_epoch(rep, e); };
      results[static_cast<std::size_t>(rep - first)] = train_run(spec, data, hook, &progress);
    } catch (...) {
      errors[static_cast<std::size_t>(rep - first)] = std::current_exception();
    }
  };
  // Whole rounds of `threads` runs take one thread each; the runs left over (fewer than
  // `threads`) take all of them one after another, so no core idles through the last round.
  // A run's bytes do not depend on its thread count.
  const int threads = std::max(1, opts.threads);
  const int rounds_end = threads > 1 ? first + count / threads * threads : first;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) if (rounds_end > first)
  for (int rep = first; rep < rounds_end; ++rep) {
    omp_set_num_threads(1);  // the model's parallel regions inside this run: one thread
    one(rep);
  }
  omp_set_num_threads(threads);
  for (int rep = rounds_end; rep < last; ++rep) one(rep);
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  progress.finish();
  if (!opts.quiet) {
    double train_s = 0, eval_s = 0, hook_s = 0;
    for (const auto& r : results) {
      train_s += r.loop.train_seconds;
      eval_s += r.loop.eval_seconds;
      hook_s += r.loop.hook_seconds;
    }
    std::fprintf(stderr,
                 "time in the runs of exp %d (summed over %d runs, this call): training "
                 "%.1f s, test-set evaluation %.1f s, detection %.1f s\n",
                 job.experiment, count, train_s, eval_s, hook_s);
  }

  if (!opts.out.empty() && whole) {
    std::vector<MetricRow> all;
    for (const auto& r : results)
      all.insert(all.end(), r.loop.metrics.begin(), r.loop.metrics.end());
    metrics::write_csv(opts.out / kMetricsFile, all);
  }
  return results;
}

std::vector<MetricRow> collect_metrics(const TrainJob& job, const std::filesystem::path& out,
                                       int reps) {
  const int last_phase = static_cast<int>(job.phases.size()) - 1;
  std::vector<MetricRow> all;
  for (int rep = 0; rep < reps; ++rep) {
    const auto path = run_dir(out, job.experiment, rep) / kCheckpointFile;
    if (!std::filesystem::exists(path))
      throw InputError(path.string() + ": missing: run " + std::to_string(rep) +
                       " has not finished an epoch (train it, e.g. --runs " + std::to_string(rep) +
                       ")");
    const Checkpoint c = read_checkpoint(path);
    if (c.config_hash != job.config_hash)
      throw InputError(path.string() + ": written for another configuration (config hash " +
                       c.config_hash + ", this job " + job.config_hash + ")");
    if (c.phase != last_phase || c.epoch != job.epochs - 1)
      throw InputError(path.string() + ": run " + std::to_string(rep) + " stopped after phase " +
                       std::to_string(c.phase) + " epoch " + std::to_string(c.epoch + 1) + " of " +
                       std::to_string(job.epochs) + "; continue it with --resume");
    all.insert(all.end(), c.metrics.begin(), c.metrics.end());
  }
  return all;
}

std::pair<int, int> parse_run_slice(const std::string& text, int reps) {
  const auto bad = [&](const std::string& why) {
    return UsageError("--runs '" + text + "': " + why + " (expected A:B for runs A..B-1, or A; " +
                      "the job has runs 0.." + std::to_string(reps - 1) + ")");
  };
  const auto num = [&](const std::string& t) {
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 6)
      throw bad("not a run number");
    return std::stoi(t);
  };
  const auto colon = text.find(':');
  const int a = num(text.substr(0, colon));
  const int b = colon == std::string::npos ? a + 1 : num(text.substr(colon + 1));
  if (a >= b) throw bad("empty slice");
  if (b > reps) throw bad("beyond the last run");
  return {a, b};
}

}  // namespace efference::train
