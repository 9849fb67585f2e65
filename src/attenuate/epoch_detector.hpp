#pragma once
// Markers detected per image on a run's test set, per condition, after an epoch (the
// paper's object-detection measure): the model predicts the flow V(t) -> V(t+1) of every
// test sample (dropout off); the prediction, resized bilinearly to the detection resolution
// and binarised (> threshold), masks frame t+1, whose masked pixels are replaced by the
// background (vision::attenuate); the detector counts the markers left visible.
//
// The raw counts do not depend on the model and are computed once, in the constructor. An
// image whose prediction is at or below the threshold everywhere is left unedited (a
// bilinear resize never exceeds its inputs' maximum), so it keeps its raw count without a
// second detection: a run whose output is dead costs only the prediction.
//
// Deterministic for any thread count: integer counts per image, summed in image order.
// Parallel over images (one detector per thread, made inside the region); called from
// inside an outer parallel region (runs in parallel) it runs on the calling thread.
#include <cstdint>
#include <vector>

#include "attenuate/conditions.hpp"
#include "attenuate/detection_images.hpp"
#include "nn/model.hpp"
#include "train/samples.hpp"

namespace efference::attenuate {

inline constexpr float kReferenceThreshold = nn::kMaskThreshold;  // the reference's

struct EpochDetection {
  std::vector<double> mean_markers;  // per condition: markers per image, test-set mean
  std::vector<std::int64_t> edited;  // per condition: images with a non-empty mask (0 for raw)
};

class EpochDetector {
 public:
  // `images` must outlive the detector; it is shared by every run of a job.
  EpochDetector(const DetectionImages& images, std::vector<Condition> conditions,
                float threshold = kReferenceThreshold);

  // `test` is the run's scaled test set, sample i matching image i.
  EpochDetection measure(nn::Model& model, const train::SampleSet& test) const;

  const std::vector<Condition>& conditions() const { return conditions_; }
  const std::vector<int>& raw_counts() const { return raw_; }
  float threshold() const { return threshold_; }

 private:
  const DetectionImages& images_;
  std::vector<Condition> conditions_;
  float threshold_;
  std::vector<int> raw_;  // markers per raw image
};

}  // namespace efference::attenuate
