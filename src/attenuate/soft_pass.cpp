// The soft conditions on the BoardCrops path of EpochDetector (epoch_detector.hpp): every
// image is predicted, the soft image made with soft_blend.hpp (soft_poisson solving only
// the mask regions that reach a crop), and a board is detected again only where its crop's
// bytes differ from the raw frame's.
#include <algorithm>
#include <cstring>

#include "attenuate/epoch_detector.hpp"
#include "attenuate/predict_chunks.hpp"
#include "markers/detector.hpp"

namespace efference::attenuate {

namespace {

struct SeenCrop {
  std::vector<std::uint8_t> pixels;
  bool found;
};

// The crop of `img` (rows of w bytes) into `out`, crop-sized; whether it differs from the
// frame's.
bool copy_crop(const std::uint8_t* img, const std::uint8_t* frame, int w, const BoardCrop& c,
               std::vector<std::uint8_t>& out) {
  out.resize(static_cast<std::size_t>(c.width) * c.height);
  bool differs = false;
  for (int y = 0; y < c.height; ++y) {
    const std::size_t at = static_cast<std::size_t>(c.y0 + y) * w + c.x0;
    std::memcpy(out.data() + static_cast<std::size_t>(y) * c.width, img + at,
                static_cast<std::size_t>(c.width));
    differs = differs || std::memcmp(img + at, frame + at, static_cast<std::size_t>(c.width)) != 0;
  }
  return differs;
}

}  // namespace

void EpochDetector::measure_soft_crops(nn::Model& model, const train::SampleSet& test,
                                       EpochDetection& out, std::vector<std::uint8_t>& edited,
                                       std::vector<std::int64_t>& changed,
                                       std::vector<std::int64_t>& calls) const {
  const std::int64_t n = images_.count;
  const std::size_t nc = conditions_.size(), nb = boards_.size();
  const int w = images_.width, h = images_.height;
  const std::uint8_t* background = images_.background.data();
  std::vector<SoftStats> stats(static_cast<std::size_t>(n));  // per image, reduced in order
  PredictChunks chunks(model, test, conditions_, positions_, threshold_);
  std::vector<bool> soft(nc);
  for (std::size_t c = 0; c < nc; ++c) soft[c] = conditions_[c].soft();
  for (std::int64_t f = 0; f < n; f += kPredictChunk) {
    const std::int64_t k = std::min<std::int64_t>(kPredictChunk, n - f);
    const std::vector<const float*> pred = chunks.predict_each(f, soft);
#pragma omp parallel
    {
      markers::MarkerDetector det;
      SoftScratch scratch;
      std::vector<std::uint8_t> img(static_cast<std::size_t>(w) * h), crop;
      std::vector<std::vector<SeenCrop>> seen(nb);
#pragma omp for schedule(dynamic, 2)
      for (std::int64_t i = f; i < f + k; ++i) {
        const auto u = static_cast<std::size_t>(i);
        const std::uint8_t* frame = images_.frame(i);
        // Some crop pixel differs from the background (reach_).
        const bool reach = crop_begin_[(u + 1) * nb] > crop_begin_[u * nb];
        for (auto& v : seen) v.clear();
        for (std::size_t c = 0; c < nc; ++c) {
          const Condition& cond = conditions_[c];
          if (!cond.soft()) continue;
          const float* p = pred[c] + (i - f) * train::kPixels;
          if (*std::max_element(p, p + train::kPixels) <= threshold_) continue;
          edited[c * static_cast<std::size_t>(n) + u] = 1;
          // The mix changes no pixel where frame and background agree: every crop stays raw.
          if (cond.blend == Blend::Weighted && !reach) continue;
          soft_attenuate(cond, frame, background, w, h, p, threshold_, img.data(), scratch,
                         &stats[u], crop_map_.data());
          int count = 0;
          for (std::size_t b = 0; b < nb; ++b) {
            const BoardCrop& bc = boards_[b];
            if (!copy_crop(img.data(), frame, w, bc, crop)) {
              count += raw_found_[u * nb + b];
              continue;
            }
            ++changed[u];
            const auto same = std::find_if(seen[b].begin(), seen[b].end(),
                                           [&](const SeenCrop& e) { return e.pixels == crop; });
            if (same != seen[b].end()) {
              count += same->found;
              continue;
            }
            const bool found = detect_in_crop(det, crop.data(), bc.width, bc);
            ++calls[u];
            seen[b].push_back({crop, found});
            count += found;
          }
          out.counts[c][u] = count;
        }
      }
    }
  }
  for (const SoftStats& s : stats) out.soft.add(s);
}

}  // namespace efference::attenuate
