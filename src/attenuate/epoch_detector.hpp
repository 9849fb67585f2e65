#pragma once
// Markers detected per image on a run's test set, per condition, after an epoch (the
// paper's object-detection measure): the model predicts the flow V(t) -> V(t+1) of every
// test sample (dropout off); the prediction, resized bilinearly to the detection resolution
// and binarised (> threshold), masks frame t+1, whose masked pixels are replaced by the
// background (vision::attenuate); the detector counts the markers left visible.
//
// Two paths give the counts:
//   WholeImage  detects on every attenuated image whole (the reference; what the measure
//               was first).
//   BoardCrops  counts each board in its crop (board_crops.hpp), for raw and attenuated
//               images alike, and detects a crop again only where attenuation changes one
//               of its pixels (the frame differs from the background under the mask);
//               every other board keeps its raw answer; a crop is detected once for
//               each set of bytes it takes in the measure, over every frame and
//               condition (crop_answers.hpp); a crop whose changed
//               pixels are all masked is the background's own crop, detected once per
//               board (on DS3's balls, 3 in 4 of the crops a trained model changes); a
//               frame whose crops all equal the background's is not even predicted.
//               These shortcuts are exact:
//               a crop's answer depends only on its pixels. The crop definition
//               itself is checked against whole-image detection on the raw images in the
//               constructor; if a marker seen in a raw frame is missing from the background,
//               or fewer than kMinCropAgreement of the raw images get their whole-image
//               count, the detector uses WholeImage instead (fallback_reason() says why).
//
// The schedules (ramp_WSa_WSb, switch_WSa_WSb: conditions.hpp) are attenuated conditions like
// WSk on both paths, with their predictions from ConditionPredictor (schedule.hpp).
//
// The soft conditions (soft_blend.hpp) take the same paths. A soft_weighted image differs
// from its frame only where the frame differs from the background, as a paste does, so it
// keeps those shortcuts. A soft_poisson image does not: the solution inside a mask region
// carries the frame's values from the region's boundary, which may lie outside every crop,
// so a crop equal to the background can still change. soft_poisson therefore predicts every
// image, and solves the mask regions that reach into some board crop, whole (a region is its
// own system, so this is exact); a crop is detected again when its bytes differ from the
// frame's, and one whose bytes equal another condition's crop of the frame is detected once.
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
#include <string>
#include <vector>

#include "attenuate/board_crops.hpp"
#include "attenuate/conditions.hpp"
#include "attenuate/detection_images.hpp"
#include "attenuate/soft_blend.hpp"
#include "nn/model.hpp"
#include "train/samples.hpp"

namespace efference::attenuate {

// Share of raw images whose crop count must equal the whole-image count (the bar).
inline constexpr double kMinCropAgreement = 0.999;

enum class DetectionPath { WholeImage, BoardCrops };

struct EpochDetection {
  std::vector<double> mean_markers;      // per condition: markers per image, test-set mean
  std::vector<std::vector<int>> counts;  // per condition, per image: markers
  // Per condition: images with a non-empty mask (0 for raw), of the predicted ones
  // (EpochDetector::predicted_images()).
  std::vector<std::int64_t> edited;
  // The work done, over all conditions. WholeImage: detector_calls are attenuated images and
  // changed the ones differing from their raw frame. BoardCrops: changed are (image,
  // condition, board) crops with a changed pixel, detector_calls the crops detected (the
  // others reused), exact_masks the frames whose mask needed vision::attenuate itself.
  std::int64_t changed = 0, detector_calls = 0, exact_masks = 0;
  SoftStats soft;  // the soft_poisson solves, over all images
};

class EpochDetector {
 public:
  // `images` must outlive the detector; it is shared by every run of a job.
  EpochDetector(const DetectionImages& images, std::vector<Condition> conditions,
                float threshold = nn::kReferenceMaskThreshold,
                DetectionPath path = DetectionPath::BoardCrops);

  // `test` is the run's scaled test set, sample i matching image i.
  EpochDetection measure(nn::Model& model, const train::SampleSet& test) const;

  const std::vector<Condition>& conditions() const { return conditions_; }
  // Per image, its place in its test sequence (sequence_positions of the images' episodes).
  const std::vector<double>& positions() const { return positions_; }
  // Markers per raw image, as the path in use counts them (the raw condition's counts).
  const std::vector<int>& raw_counts() const { return raw_; }
  // Markers per raw image, detected whole.
  const std::vector<int>& whole_image_raw_counts() const { return raw_whole_; }
  float threshold() const { return threshold_; }
  DetectionPath path() const { return path_; }
  // Why BoardCrops was asked for and WholeImage is used; empty otherwise.
  const std::string& fallback_reason() const { return fallback_; }
  // The boards located in the background (empty unless BoardCrops was asked for).
  const std::vector<BoardCrop>& boards() const { return boards_; }
  // Raw images whose crop count equals the whole-image count (BoardCrops asked for).
  std::int64_t raw_crop_agreement() const { return raw_agree_; }
  // The images a BoardCrops measure predicts: those where some crop differs from the
  // background (the others keep their raw counts under any mask). WholeImage: all.
  std::int64_t predicted_images() const {
    return path_ == DetectionPath::BoardCrops ? static_cast<std::int64_t>(reach_.size())
                                              : images_.count;
  }

 private:
  void prepare_crops(const std::vector<std::uint32_t>& raw_ids);
  EpochDetection measure_whole(nn::Model& model, const train::SampleSet& test) const;
  EpochDetection measure_crops(nn::Model& model, const train::SampleSet& test) const;
  // The soft conditions' part of measure_crops (soft_pass.cpp); per (condition, image)
  // `edited` and per image `changed` and `calls` as there.
  void measure_soft_crops(nn::Model& model, const train::SampleSet& test, EpochDetection& out,
                          std::vector<std::uint8_t>& edited, std::vector<std::int64_t>& changed,
                          std::vector<std::int64_t>& calls) const;

  const DetectionImages& images_;
  std::vector<Condition> conditions_;
  std::vector<double> positions_;
  float threshold_;
  DetectionPath path_;
  std::string fallback_;
  std::vector<int> raw_, raw_whole_;
  std::vector<BoardCrop> boards_;
  std::int64_t raw_agree_ = 0;
  // BoardCrops, per (image, board) at index image * boards + board: whether the raw crop
  // shows the board's id, and the crop's pixels where frame and background differ
  // (indices into the image, raster order) in crop_px_[crop_begin_[k], crop_begin_[k + 1]).
  std::vector<std::uint8_t> raw_found_;
  std::vector<std::int64_t> crop_class_;        // the first image with the same crop (crop_classes)
  std::vector<std::uint8_t> background_found_;  // per board: whether its background crop shows it
  std::vector<std::uint32_t> crop_px_;
  std::vector<std::size_t> crop_begin_;
  std::vector<std::int64_t> reach_;     // images with such pixels in some crop, ascending
  std::vector<std::uint8_t> crop_map_;  // per pixel: 1 inside some board's crop
};

}  // namespace efference::attenuate
