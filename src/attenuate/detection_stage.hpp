#pragma once
// The optional [detect] table of a training job: when present, every run attenuates and
// counts markers on its test set after every epoch, and the counts go into metrics.csv as
// `markers` rows (analysis/METRICS.md), one per condition.
//
//   [detect]
//   conditions = ["raw", "MIW", "WS0", "WS1", "WS2", "WS3", "WS4", "WS5"]   # the default
//   threshold = 0.001          # binarisation of the resized prediction (the reference's)
//   soft = false               # true: also soft_poisson and soft_weighted (soft_blend.hpp)
//   soft_scale = 0.01          # soft_weighted's s (> threshold); only with soft = true
//   schedules = []             # time-varying weights (conditions.hpp), added after the
//                              # conditions: "ramp_WSa_WSb" (WSa to WSb linearly over each
//                              # test sequence), "switch_WSa_WSb" (per frame WSa, or WSb where
//                              # MIW's mask covers more than switch_share of the frame)
//   switch_share = 0.1         # the switch's share of masked cells, in [0, 1]; only with a
//                              # switch schedule
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "attenuate/conditions.hpp"
#include "attenuate/epoch_detector.hpp"
#include "config/config.hpp"
#include "train/trainer.hpp"

namespace efference::attenuate {

struct DetectSettings {
  bool enabled = false;  // the job has a [detect] table
  std::vector<Condition> conditions;
  float threshold = nn::kReferenceMaskThreshold;
  bool soft = false;
  float soft_scale = kSoftScale;
  float switch_share = kSwitchShare;  // the switch schedules' (also in their conditions)
};

// Marks the table's keys on `cfg` (the caller runs cfg.finish()). Errors name file and line.
DetectSettings read_detect_settings(const config::Config& cfg);

// The end-of-epoch hook for train::run_job: one `markers` row per condition, and each
// attenuated condition's main_masked, flow_iou, arm_iou and val_main (condition_masks.hpp).
// Thread-safe (runs in parallel call it at once); `detector` must outlive the job.
std::function<void(int rep, train::EpochEnd&)> detection_hook(const EpochDetector& detector);

// What a job with a [detect] table runs: the test images, loaded once and shared by every
// run, and the detector holding their raw counts. Made before training, so a dataset
// without detection images fails before any epoch. Not movable (the detector refers to the
// images).
class DetectionStage {
 public:
  DetectionStage(const DetectSettings& job, const std::filesystem::path& test);
  DetectionStage(const DetectionStage&) = delete;
  DetectionStage& operator=(const DetectionStage&) = delete;
  std::function<void(int rep, train::EpochEnd&)> hook() const { return detection_hook(detector_); }
  // The rows the hook adds, for one model on the stage's test set (`test`, scaled as the run
  // trained) at (experiment, phase, run, epoch): what `efference detect` recounts.
  std::vector<metrics::MetricRow> rows(nn::Model& model, const train::SampleSet& test,
                                       int experiment, int phase, int run, int epoch) const;
  // "8 conditions after every epoch on N test images of FILE (WxH); raw: X markers per image;
  // counted in 9 board crops (...)" or why whole images are detected instead
  std::string describe() const;
  // An epoch's detection in training samples, the progress line's first guess
  // (train::JobOptions::hook_progress): every test image predicted under every attenuated
  // condition, by the detection and by condition_masks, at a prediction's share of a training
  // sample's FLOPs. Crop detection comes on top; each run measures it.
  std::uint64_t progress_units(const nn::ModelOptions& model) const;

 private:
  std::filesystem::path test_;
  DetectionImages images_;
  EpochDetector detector_;
};

// Null when the job has no [detect] table: train::run_job then gets an empty hook.
std::unique_ptr<DetectionStage> make_detection_stage(const DetectSettings& job,
                                                     const std::filesystem::path& test);

}  // namespace efference::attenuate
