#pragma once
// How many markers the detector finds on a dataset's raw test frames, and whether it finds
// anything it should not: the scene's occlusion budget, measured (efference markers).
#include <array>
#include <cstdint>

#include "attenuate/detection_images.hpp"
#include "markers/detector.hpp"

namespace efference::attenuate {

struct MarkerCensus {
  std::int64_t frames = 0;
  int background_found = 0;  // distinct ids 0..8 on the stored background image
  double mean_found = 0;     // distinct ids 0..8 per raw frame
  std::array<double, markers::kNumMarkers> board_rate{};  // share of frames finding board k
  std::array<std::int64_t, markers::kNumMarkers + 1> histogram{};  // frames finding 0..9
  // Accepted detections (decision margin >= markers::kMinDecisionMargin) that are not a board:
  // an id outside 0..8, a second quad decoding to the same id, or an id found more than
  // kFalseRadiusPx from where the background shows it. Counted on the background too.
  std::int64_t false_detections = 0;
};
inline constexpr double kFalseRadiusPx = 12.0;

MarkerCensus marker_census(const DetectionImages& images, int threads = 1);

}  // namespace efference::attenuate
