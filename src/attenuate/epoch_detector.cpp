#include "attenuate/epoch_detector.hpp"

#include <omp.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "attenuate/predict_chunks.hpp"
#include "markers/detector.hpp"
#include "vision/attenuate.hpp"

namespace efference::attenuate {

EpochDetector::EpochDetector(const DetectionImages& images, std::vector<Condition> conditions,
                             float threshold, DetectionPath path)
    : images_(images),
      conditions_(std::move(conditions)),
      positions_(sequence_positions(images.episode)),
      threshold_(threshold),
      path_(path) {
  if (images.count < 1 || images.width < 1 || images.height < 1)
    throw std::invalid_argument("EpochDetector: no detection images");
  const std::int64_t n = images.count;
  raw_whole_.assign(static_cast<std::size_t>(n), 0);
  std::vector<std::uint32_t> ids(static_cast<std::size_t>(n), 0);  // bit k: marker k detected
#pragma omp parallel
  {
    markers::MarkerDetector det;
#pragma omp for schedule(dynamic, 8)
    for (std::int64_t i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      for (int id : det.detect_ids(images.frame(i), images.width, images.height, images.width)) {
        ids[u] |= std::uint32_t{1} << id;
        ++raw_whole_[u];
      }
    }
  }
  if (path_ == DetectionPath::BoardCrops) prepare_crops(ids);
  raw_ = raw_whole_;
  if (path_ == DetectionPath::BoardCrops) {
    const std::size_t nb = boards_.size();
    for (std::size_t u = 0; u < raw_.size(); ++u)
      raw_[u] = static_cast<int>(
          std::count(raw_found_.begin() + static_cast<std::ptrdiff_t>(u * nb),
                     raw_found_.begin() + static_cast<std::ptrdiff_t>((u + 1) * nb), 1));
  }
}

EpochDetection EpochDetector::measure(nn::Model& model, const train::SampleSet& test) const {
  if (test.count != images_.count)
    throw std::invalid_argument("EpochDetector::measure: test set has " +
                                std::to_string(test.count) + " samples, detection images " +
                                std::to_string(images_.count));
  EpochDetection out =
      path_ == DetectionPath::BoardCrops ? measure_crops(model, test) : measure_whole(model, test);
  for (const std::vector<int>& c : out.counts) {
    std::int64_t sum = 0;
    for (int v : c) sum += v;
    out.mean_markers.push_back(static_cast<double>(sum) / static_cast<double>(images_.count));
  }
  return out;
}

EpochDetection EpochDetector::measure_whole(nn::Model& model, const train::SampleSet& test) const {
  const std::int64_t n = images_.count;
  EpochDetection out;
  const std::size_t px = static_cast<std::size_t>(images_.width) * images_.height;
  PredictChunks chunks(model, test, conditions_, positions_, threshold_);
  std::vector<std::uint8_t> changed(static_cast<std::size_t>(n));
  std::vector<SoftStats> soft(static_cast<std::size_t>(n));  // per image, reduced in order
  for (std::size_t c = 0; c < conditions_.size(); ++c) {
    std::vector<int>& counts = out.counts.emplace_back(raw_);
    std::int64_t edited = 0;
    if (conditions_[c].attenuated) {
      std::fill(changed.begin(), changed.end(), 0);
      for (std::int64_t f = 0; f < n; f += kPredictChunk) {
        const std::vector<float>& pred = chunks.predict(f, c);
        const auto k = std::min<std::int64_t>(kPredictChunk, n - f);
#pragma omp parallel reduction(+ : edited)
        {
          markers::MarkerDetector det;
          std::vector<std::uint8_t> img(px);
          SoftScratch scratch;
#pragma omp for schedule(dynamic, 8)
          for (std::int64_t i = f; i < f + k; ++i) {
            const float* p = pred.data() + (i - f) * train::kPixels;
            const auto u = static_cast<std::size_t>(i);
            if (*std::max_element(p, p + train::kPixels) <= threshold_) continue;
            ++edited;
            if (conditions_[c].soft())
              soft_attenuate(conditions_[c], images_.frame(i), images_.background.data(),
                             images_.width, images_.height, p, threshold_, img.data(), scratch,
                             &soft[u]);
            else
              vision::attenuate(images_.frame(i), images_.background.data(), images_.width,
                                images_.height, p, threshold_, img.data());
            changed[u] = std::memcmp(img.data(), images_.frame(i), px) != 0;
            counts[u] = det.count(img.data(), images_.width, images_.height, images_.width);
          }
        }
      }
      for (std::uint8_t v : changed) out.changed += v;
      out.detector_calls += edited;
    }
    out.edited.push_back(edited);
  }
  for (const SoftStats& st : soft) out.soft.add(st);
  return out;
}

}  // namespace efference::attenuate
