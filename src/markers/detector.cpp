#include "markers/detector.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <algorithm>
#include <string>

#include "core/error.hpp"

namespace efference::markers {

MarkerDetector::MarkerDetector(int threads) {
  if (threads < 1 || threads > 64)
    throw UsageError("MarkerDetector: threads must be in [1, 64], got " + std::to_string(threads));
  tf_ = tag36h11_create();
  td_ = apriltag_detector_create();
  apriltag_detector_add_family_bits(td_, tf_, 1);
  td_->quad_decimate = 1.0f;
  td_->quad_sigma = 0.0f;
  td_->refine_edges = true;
  td_->decode_sharpening = 0.25;
  td_->nthreads = threads;
  td_->debug = false;
}

MarkerDetector::~MarkerDetector() {
  apriltag_detector_destroy(td_);
  tag36h11_destroy(tf_);
}

std::vector<Detection> MarkerDetector::detect_unfiltered(const std::uint8_t* gray, int w, int h,
                                                         int stride) {
  if (!gray || w < 1 || h < 1 || stride < w)
    throw InputError("MarkerDetector::detect: bad image " + std::to_string(w) + "x" +
                     std::to_string(h) + " stride " + std::to_string(stride));
  // libapriltag only reads the image; its struct has no const member.
  image_u8_t im{w, h, stride, const_cast<std::uint8_t*>(gray)};
  zarray_t* dets = apriltag_detector_detect(td_, &im);
  std::vector<Detection> all;
  for (int i = 0; i < zarray_size(dets); ++i) {
    apriltag_detection_t* d = nullptr;
    zarray_get(dets, i, &d);
    if (d->decision_margin < kMinDecisionMargin) continue;
    Detection det{d->id, d->decision_margin, d->hamming, {d->c[0], d->c[1]}, {}};
    for (int k = 0; k < 4; ++k) det.corners[k][0] = d->p[k][0], det.corners[k][1] = d->p[k][1];
    all.push_back(det);
  }
  apriltag_detections_destroy(dets);
  return all;
}

std::vector<Detection> MarkerDetector::detect(const std::uint8_t* gray, int w, int h, int stride) {
  std::vector<Detection> best;
  for (const Detection& det : detect_unfiltered(gray, w, h, stride)) {
    if (det.id < 0 || det.id >= kNumMarkers) continue;
    auto it =
        std::find_if(best.begin(), best.end(), [&](const Detection& b) { return b.id == det.id; });
    if (it == best.end())
      best.push_back(det);
    else if (det.decision_margin > it->decision_margin)
      *it = det;
  }
  std::sort(best.begin(), best.end(),
            [](const Detection& a, const Detection& b) { return a.id < b.id; });
  return best;
}

std::vector<int> MarkerDetector::detect_ids(const std::uint8_t* gray, int w, int h, int stride) {
  std::vector<int> ids;
  for (const auto& d : detect(gray, w, h, stride)) ids.push_back(d.id);
  return ids;
}

int MarkerDetector::count(const std::uint8_t* gray, int w, int h, int stride) {
  return static_cast<int>(detect(gray, w, h, stride).size());
}

}  // namespace efference::markers
