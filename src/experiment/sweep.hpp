#pragma once
// A job file's [sweep] table: one job turned into named variants, each the job with some keys
// set to other values, run side by side under OUT/<variant>/.
//
//   [sweep]
//   mode = "grid"                                     # "grid" (default): every combination;
//                                                     # "zip": the i-th values of every list
//   "detect.threshold" = [0.0005, 0.001, 0.002, 0.005]
//   "train.replay" = [0.0, 0.2]                       # any key of the job, as TABLE.KEY
//
// A variant's name is its settings, each key by its last component unless two keys share it:
// "threshold=0.002" or "threshold=0.002,replay=0.2" (characters other than letters, digits
// and ".+-_=," become "_"). Its configuration is the job file with the variant's settings
// applied as --set overrides after the command line's, and [sweep] removed: its job.toml and
// config hash are those of `efference run` on that command line.
//
// Variants whose configurations are equal once [detect] is removed (the training hash) train
// the same models, byte for byte: the first of them trains, keeping every epoch's weights, and
// the others are detection-only: their rows are recounted from its weights
// (experiment/redetect.hpp), the same bytes as training them again.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "config/config.hpp"

namespace efference::experiment {

struct SweepVariant {
  std::string name;                   // its directory under OUT
  std::vector<std::string> settings;  // "detect.threshold=0.002", in the [sweep] keys' order
  std::string config_hash;            // of its effective job (ExperimentJob::config_hash)
  std::string training_hash;          // of the job without [detect], with the datasets'
  int parent = -1;                    // detection-only: the variant it recounts; -1 trains
  bool detection_only() const { return parent >= 0; }
};

struct Sweep {
  std::string mode = "grid";
  std::vector<std::string> keys;  // TABLE.KEY, in the file's order
  std::vector<SweepVariant> variants;
};

// Whether the job file has a [sweep] table (with its overrides applied).
bool has_sweep(const config::Config& cfg);

// The variants of `cfg`'s [sweep], each checked as a whole job: `variant_config` gives each
// one's configuration and `hashes` its (config hash, training hash). ConfigError naming the
// file and line: an unknown mode, a key that is not TABLE.KEY, an empty or nested list, zip
// lists of different lengths, two variants of one name.
using VariantHashes = std::pair<std::string, std::string>;
Sweep read_sweep(const config::Config& cfg,
                 const std::function<VariantHashes(const std::vector<std::string>&)>& hashes);

// The job file with `settings` applied after `overrides`, [sweep] removed.
config::Config variant_config(const std::filesystem::path& job_file,
                              const std::vector<std::string>& overrides,
                              const std::vector<std::string>& settings);

// OUT/sweep.csv (report::kSweepFile, its header report::kSweepHeader): settings joined by
// ";", kind "trained" or "detection-only".
std::string sweep_csv(const Sweep& s);

}  // namespace efference::experiment
