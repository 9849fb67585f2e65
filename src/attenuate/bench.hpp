#pragma once
// The benchmark behind `efference bench detect`: the per-epoch detection measure on a
// dataset's test part, both paths in one invocation with the masks of one live model:
// whole-image detection of every attenuated image (the reference) and the board-crop
// shortcut (epoch_detector.hpp). It reports the speed-up, the agreement of the per-image
// counts, and how much the masks change, since a model whose output is dead masks nothing and
// makes any path look fast. With `soft` the soft conditions are timed and compared too, with
// their Poisson solves.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "attenuate/epoch_detector.hpp"
#include "train/samples.hpp"

namespace efference::attenuate {

struct DetectBenchOptions {
  std::filesystem::path data;
  // A run's checkpoint.bin to predict with; without one, a model is trained on `data` until
  // its output is above zero on a share of the test pixels in [alive_lo, alive_hi].
  std::optional<std::filesystem::path> model;
  std::string variant = "as-coded";  // of the trained model
  train::Scaling scaling = train::Scaling::Limits;
  nn::OutputActivation output = nn::OutputActivation::Leaky;  // in training, as the jobs'
  std::uint64_t train_seed = 3;
  int train_epochs = 40;
  double alive_lo = 0.1, alive_hi = 0.5;
  bool soft = false;  // also soft_poisson and soft_weighted
  float threshold = nn::kReferenceMaskThreshold;
};

// One path's side of the comparison.
struct PathTiming {
  double setup_seconds = 0, seconds = 0;
  EpochDetection detection;
};

struct DetectBench {
  int threads = 1;
  std::string model_source, variant, scaling;
  int epochs = 0;                           // trained (a checkpoint's: of its last phase)
  double main_active = 0;                   // share of test pixels predicted above zero
  double train_seconds = 0;                 // loading or training the model
  std::int64_t images = 0, attenuated = 0;  // test images; attenuated image-conditions
  int width = 0, height = 0;
  std::vector<std::string> conditions;
  bool soft = false;                           // the soft conditions are among them
  double edited_share = 0, changed_share = 0;  // of attenuated image-conditions
  PathTiming whole, crops;
  bool fell_back = false;  // the board-crop detector chose whole images
  std::string fallback_reason;
  std::size_t boards = 0;
  double raw_crop_agreement = 0;  // share of raw images whose crop count is the whole count
  std::int64_t predicted_images = 0;
  double speedup = 0, agreement = 0, agreement_attenuated = 0;
};

// Throws InputError for a file that is no dataset or checkpoint.
DetectBench bench_detect(const DetectBenchOptions& o, int threads);
// Warnings for stderr (a dead or out-of-range model), one per line; empty when none.
std::string bench_warnings(const DetectBench& b, const DetectBenchOptions& o);
std::string to_json(const DetectBench& b);  // one line
std::string to_text(const DetectBench& b);

}  // namespace efference::attenuate
