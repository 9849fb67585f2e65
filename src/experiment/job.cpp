#include "experiment/job.hpp"

#include <cstdio>
#include <map>
#include <set>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace efference::experiment {

std::string data_config_hash(const std::string& canonical,
                             const std::vector<DatasetSpec>& datasets) {
  std::string all = canonical;
  for (const auto& d : datasets) all += "\n# dataset " + d.name + " " + d.job.hash;
  return fnv1a_hex(all);
}

ExperimentJob read_experiment_job(const config::Config& cfg, const std::filesystem::path& data_dir,
                                  std::optional<std::int64_t> samples,
                                  std::optional<std::int64_t> test_samples) {
  ExperimentJob job;
  job.reps = static_cast<int>(cfg.get_int("run.reps", 10, 1, 10000));
  job.train = train::read_train_job(cfg);
  std::set<std::string> trained;  // dataset names some training phase uses
  for (const auto& phase : job.train.phases)
    for (const auto& f : phase) trained.insert(f.string());
  std::map<std::string, std::filesystem::path> files;
  for (const config::Config& d : cfg.table_array("dataset")) {
    DatasetSpec spec;
    spec.name = d.require_string("name");
    if (spec.name.empty() || spec.name.find_first_of("/,. \t") != std::string::npos)
      throw ConfigError(d.where("name") + ": dataset name '" + spec.name +
                        "' must be non-empty, without '/', ',', '.' or spaces");
    if (files.count(spec.name))
      throw ConfigError(d.where("name") + ": dataset '" + spec.name + "' is declared twice");
    const std::string scenario = d.require_string("scenario");
    if (!std::filesystem::exists(scenario))
      throw ConfigError(d.where("scenario") + ": scenario file '" + scenario +
                        "' not found (paths are taken relative to the working directory, " +
                        std::filesystem::current_path().string() + ")");
    std::vector<std::string> overrides = d.get_strings("set", {});
    // The file's samples are read (and checked) even when --samples overrides them: a key
    // left unread would be reported as unknown.
    std::optional<std::int64_t> n;
    if (d.has("samples")) n = d.get_int("samples", 25000, 1, 100'000'000);
    if (samples) n = samples;
    const bool tested_only = !trained.count(spec.name);
    if (test_samples && tested_only) n = test_samples;
    if (n) overrides.push_back("dataset.samples=" + std::to_string(*n));
    // Only its test part is ever read: the episodes before it are not simulated. The test
    // samples are the ones the whole collection would hold (episodes are seeded by index).
    if (tested_only) overrides.push_back("dataset.test_only=true");
    spec.job = generate::load_scenario(config::Config::load(scenario, overrides));
    spec.file = data_dir / (spec.name + "-" + spec.job.hash + ".h5");
    files[spec.name] = spec.file;
    job.datasets.push_back(std::move(spec));
  }
  const auto resolve = [&](std::filesystem::path& p, const std::string& key) {
    auto it = files.find(p.string());
    if (it != files.end()) {
      p = it->second;
    } else if (!std::filesystem::exists(p)) {
      std::string names;
      for (const auto& [k, v] : files) names += (names.empty() ? "" : ", ") + k;
      throw ConfigError(cfg.where(key) + ": '" + p.string() + "' is neither a [[dataset]] name (" +
                        (names.empty() ? "none" : names) + ") nor an existing file");
    }
  };
  for (auto& phase : job.train.phases)
    for (auto& f : phase) resolve(f, "train.phases");
  resolve(job.train.test, "train.test");
  for (auto& a : job.train.also_tests) resolve(a.test, "train.also_test");
  job.detect = attenuate::read_detect_settings(cfg);
  cfg.finish();
  job.canonical = cfg.canonical();
  // --samples changes the data without changing the job file: the hash that checkpoints are
  // checked against covers the datasets' configurations too.
  job.config_hash = data_config_hash(job.canonical, job.datasets);
  job.train.config_hash = job.config_hash;
  return job;
}

}  // namespace efference::experiment
