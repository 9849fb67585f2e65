#include "attenuate/epoch_detector.hpp"

#include <omp.h>

#include <algorithm>
#include <stdexcept>

#include "markers/detector.hpp"
#include "vision/attenuate.hpp"

namespace efference::attenuate {

namespace {
constexpr int kPredictChunk = 256;
constexpr int kPixels = nn::kImage * nn::kImage;
}  // namespace

EpochDetector::EpochDetector(const DetectionImages& images, std::vector<Condition> conditions,
                             float threshold)
    : images_(images), conditions_(std::move(conditions)), threshold_(threshold) {
  if (images.count < 1 || images.width < 1 || images.height < 1)
    throw std::invalid_argument("EpochDetector: no detection images");
  raw_.assign(static_cast<std::size_t>(images.count), 0);
  const std::int64_t n = images.count;
#pragma omp parallel
  {
    markers::MarkerDetector det;
#pragma omp for schedule(dynamic, 8)
    for (std::int64_t i = 0; i < n; ++i)
      raw_[static_cast<std::size_t>(i)] =
          det.count(images.frame(i), images.width, images.height, images.width);
  }
}

EpochDetection EpochDetector::measure(nn::Model& model, const train::SampleSet& test) const {
  const std::int64_t n = images_.count;
  if (test.count != n)
    throw std::invalid_argument("EpochDetector::measure: test set has " +
                                std::to_string(test.count) + " samples, detection images " +
                                std::to_string(n));
  EpochDetection out;
  std::vector<float> pred(static_cast<std::size_t>(n) * kPixels);
  std::vector<int> counts(static_cast<std::size_t>(n));
  train::BatchBuffer buf(kPredictChunk);
  const std::size_t px = static_cast<std::size_t>(images_.width) * images_.height;
  for (const Condition& c : conditions_) {
    std::int64_t edited = 0;
    if (!c.attenuated) {
      std::copy(raw_.begin(), raw_.end(), counts.begin());
    } else {
      for (std::int64_t f = 0; f < n; f += kPredictChunk) {
        const int k = static_cast<int>(std::min<std::int64_t>(kPredictChunk, n - f));
        model.predict(buf.range(test, f, k), pred.data() + f * kPixels, nullptr,
                      c.weights ? &*c.weights : nullptr);
      }
#pragma omp parallel reduction(+ : edited)
      {
        markers::MarkerDetector det;
        std::vector<std::uint8_t> img(px);
#pragma omp for schedule(dynamic, 8)
        for (std::int64_t i = 0; i < n; ++i) {
          const float* p = pred.data() + i * kPixels;
          const auto u = static_cast<std::size_t>(i);
          if (*std::max_element(p, p + kPixels) <= threshold_) {
            counts[u] = raw_[u];
            continue;
          }
          ++edited;
          vision::attenuate(images_.frame(i), images_.background.data(), images_.width,
                            images_.height, p, threshold_, img.data());
          counts[u] = det.count(img.data(), images_.width, images_.height, images_.width);
        }
      }
    }
    std::int64_t sum = 0;
    for (int v : counts) sum += v;
    out.mean_markers.push_back(static_cast<double>(sum) / static_cast<double>(n));
    out.edited.push_back(edited);
  }
  return out;
}

}  // namespace efference::attenuate
