#include "attenuate/census.hpp"

#include <omp.h>

#include <cmath>
#include <memory>
#include <vector>

namespace efference::attenuate {
namespace {

struct FrameCount {
  std::array<bool, markers::kNumMarkers> found{};
  int false_detections = 0;
};

// Board centres are where the background shows them; a board missing there has none, so any
// detection of it counts as false.
FrameCount count_frame(markers::MarkerDetector& det, const std::uint8_t* img, int w, int h,
                       const std::array<const markers::Detection*, markers::kNumMarkers>& home) {
  FrameCount c;
  for (const auto& d : det.detect_unfiltered(img, w, h, w)) {
    const bool board = d.id >= 0 && d.id < markers::kNumMarkers && home[d.id] &&
                       std::hypot(d.center[0] - home[d.id]->center[0],
                                  d.center[1] - home[d.id]->center[1]) <= kFalseRadiusPx;
    if (!board || c.found[d.id]) {
      ++c.false_detections;
      continue;
    }
    c.found[d.id] = true;
  }
  return c;
}

}  // namespace

MarkerCensus marker_census(const DetectionImages& im, int threads) {
  MarkerCensus out;
  out.frames = im.count;
  markers::MarkerDetector bg_det;
  const auto bg = bg_det.detect(im.background.data(), im.width, im.height, im.width);
  std::array<const markers::Detection*, markers::kNumMarkers> home{};
  for (const auto& d : bg) home[d.id] = &d;
  out.background_found = static_cast<int>(bg.size());
  out.false_detections +=
      count_frame(bg_det, im.background.data(), im.width, im.height, home).false_detections;

  std::vector<FrameCount> counts(static_cast<std::size_t>(im.count));
#pragma omp parallel num_threads(threads)
  {
    markers::MarkerDetector det;
#pragma omp for schedule(dynamic, 8)
    for (std::int64_t i = 0; i < im.count; ++i)
      counts[i] = count_frame(det, im.frame(i), im.width, im.height, home);
  }
  // Reduced in frame order: the same sums for any thread count.
  std::int64_t found = 0;
  for (const auto& c : counts) {
    int n = 0;
    for (int k = 0; k < markers::kNumMarkers; ++k) {
      n += c.found[k];
      out.board_rate[k] += c.found[k];
    }
    found += n;
    ++out.histogram[n];
    out.false_detections += c.false_detections;
  }
  if (im.count > 0) {
    out.mean_found = static_cast<double>(found) / static_cast<double>(im.count);
    for (auto& r : out.board_rate) r /= static_cast<double>(im.count);
  }
  return out;
}

}  // namespace efference::attenuate
