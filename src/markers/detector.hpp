#pragma once
// AprilTag tag36h11 detection of the nine scene markers (ids 0..8), a thin owner of
// libapriltag's detector and family.
//
// Settings, chosen for the 320x240 detection image (tags there are ~25-60 px wide):
//   quad_decimate 1    decimating by 2 halves the tag edges to 2-3 px per cell, where
//                      quads start to be missed;
//   quad_sigma 0       the renderer's images are noise-free;
//   refine_edges 1, decode_sharpening 0.25 (library defaults);
//   bits corrected 1   (hamming <= 1 accepted) and decision_margin >= kMinDecisionMargin:
//                      half-occluded tags then fail instead of decoding to a wrong id.
//   nthreads           1 by default: the generator runs one detector per OpenMP thread.
// Each MarkerDetector owns its own family: libapriltag writes its decode table into the
// family when the family is added, so a family must not be shared between detectors.
// Detectors are independent, so one per thread is safe; one detector is not re-entrant.
#include <cstdint>
#include <vector>

struct apriltag_detector;
struct apriltag_family;

namespace efference::markers {

inline constexpr int kNumMarkers = 9;  // ids 0..8
inline constexpr float kMinDecisionMargin = 30.f;

struct Detection {
  int id;
  float decision_margin;
  int hamming;
  double center[2];      // pixels
  double corners[4][2];  // pixels, the tag's outer black border (libapriltag's order)
};

class MarkerDetector {
 public:
  explicit MarkerDetector(int threads = 1);
  ~MarkerDetector();
  MarkerDetector(const MarkerDetector&) = delete;
  MarkerDetector& operator=(const MarkerDetector&) = delete;

  // All accepted detections of ids 0..8 (at most one per id: the one with the highest
  // decision margin), sorted by id. gray: h rows of `stride` bytes, w <= stride.
  std::vector<Detection> detect(const std::uint8_t* gray, int w, int h, int stride);
  // Every decoded quad with decision_margin >= kMinDecisionMargin, of any id of the family and
  // duplicates included, in the library's order: what detect() filters (for counting false
  // detections).
  std::vector<Detection> detect_unfiltered(const std::uint8_t* gray, int w, int h, int stride);
  // Distinct ids 0..8 detected, ascending.
  std::vector<int> detect_ids(const std::uint8_t* gray, int w, int h, int stride);
  // Number of distinct ids 0..8 detected.
  int count(const std::uint8_t* gray, int w, int h, int stride);

 private:
  apriltag_detector* td_ = nullptr;
  apriltag_family* tf_ = nullptr;
};

}  // namespace efference::markers
