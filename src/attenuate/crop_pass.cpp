// The BoardCrops path of EpochDetector (epoch_detector.hpp): the set-up on the raw images
// and the per-epoch pass.
#include <algorithm>
#include <bit>
#include <cstring>

#include "attenuate/crop_answers.hpp"
#include "attenuate/epoch_detector.hpp"
#include "attenuate/predict_chunks.hpp"
#include "attenuate/sparse_mask.hpp"
#include "core/error.hpp"

namespace efference::attenuate {

namespace {

std::string id_list(std::uint32_t bits) {
  std::string s;
  for (int k = 0; k < 32; ++k)
    if (bits >> k & 1) s += (s.empty() ? "" : ", ") + std::to_string(k);
  return s;
}

// One thread's state for the pass over a frame's conditions.
struct FrameScratch {
  std::vector<std::uint64_t> bits;  // a crop's masked changed pixels under one condition
  std::vector<std::uint8_t> crop;
  ExactMask::Scratch exact;
};

// Whether bits 0 .. n-1 are all set (the tail beyond n is zero).
bool all_set(const std::vector<std::uint64_t>& bits, std::size_t n) {
  std::size_t set = 0;
  for (std::uint64_t word : bits) set += static_cast<std::size_t>(std::popcount(word));
  return set == n;
}

}  // namespace

void EpochDetector::prepare_crops(const std::vector<std::uint32_t>& raw_ids) {
  const auto fall_back = [&](std::string why) {
    fallback_ = std::move(why);
    path_ = DetectionPath::WholeImage;
  };
  try {
    boards_ = locate_boards(images_.background.data(), images_.width, images_.height);
  } catch (const InputError&) {
    return fall_back("the background shows no marker");
  }
  std::uint32_t located = 0, seen = 0;
  for (const BoardCrop& b : boards_) located |= std::uint32_t{1} << b.id;
  for (std::uint32_t s : raw_ids) seen |= s;
  if (seen & ~located)
    return fall_back("marker(s) " + id_list(seen & ~located) +
                     " detected in raw frames but not in the background");

  const std::int64_t n = images_.count;
  const std::size_t nb = boards_.size();
  const int w = images_.width;
  raw_found_.assign(static_cast<std::size_t>(n) * nb, 0);
  crop_class_ = crop_classes(images_, boards_);
  std::vector<std::vector<std::uint32_t>> px(static_cast<std::size_t>(n) * nb);
#pragma omp parallel
  {
    markers::MarkerDetector det;
#pragma omp for schedule(dynamic, 8)
    for (std::int64_t i = 0; i < n; ++i) {
      const std::uint8_t* frame = images_.frame(i);
      for (std::size_t b = 0; b < nb; ++b) {
        const BoardCrop& c = boards_[b];
        const std::size_t k = static_cast<std::size_t>(i) * nb + b;
        if (crop_class_[k] != i) continue;  // the class's first image answers for it
        raw_found_[k] = detect_in_crop(det, frame + c.y0 * w + c.x0, w, c);
        for (int y = c.y0; y < c.y0 + c.height; ++y)
          for (int x = c.x0; x < c.x0 + c.width; ++x) {
            const auto p = static_cast<std::uint32_t>(y * w + x);
            if (frame[p] != images_.background[p]) px[k].push_back(p);
          }
      }
    }
  }
  for (std::size_t k = 0; k < raw_found_.size(); ++k) {
    const auto first = static_cast<std::size_t>(crop_class_[k]) * nb + k % nb;
    raw_found_[k] = raw_found_[first];
    if (first != k) px[k] = px[first];
  }
  for (std::int64_t i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const auto first = raw_found_.begin() + static_cast<std::ptrdiff_t>(u * nb);
    const int crops =
        static_cast<int>(std::count(first, first + static_cast<std::ptrdiff_t>(nb), 1));
    raw_agree_ += crops == raw_whole_[u];
  }
  if (static_cast<double>(raw_agree_) < kMinCropAgreement * static_cast<double>(n))
    return fall_back("board crops give the whole-image count on only " +
                     std::to_string(raw_agree_) + " of " + std::to_string(n) + " raw images");
  crop_begin_.assign(px.size() + 1, 0);
  for (std::size_t k = 0; k < px.size(); ++k) crop_begin_[k + 1] = crop_begin_[k] + px[k].size();
  crop_px_.reserve(crop_begin_.back());
  for (const auto& v : px) crop_px_.insert(crop_px_.end(), v.begin(), v.end());
  for (std::int64_t i = 0; i < n; ++i)
    if (crop_begin_[static_cast<std::size_t>(i + 1) * nb] >
        crop_begin_[static_cast<std::size_t>(i) * nb])
      reach_.push_back(i);
  markers::MarkerDetector det;
  background_found_.clear();
  for (const BoardCrop& c : boards_)
    background_found_.push_back(
        detect_in_crop(det, images_.background.data() + c.y0 * w + c.x0, w, c));
  crop_map_.assign(static_cast<std::size_t>(w) * images_.height, 0);
  for (const BoardCrop& c : boards_)
    for (int y = c.y0; y < c.y0 + c.height; ++y)
      std::fill_n(crop_map_.begin() + y * w + c.x0, c.width, std::uint8_t{1});
}

EpochDetection EpochDetector::measure_crops(nn::Model& model, const train::SampleSet& test) const {
  const std::int64_t n = images_.count;
  const std::size_t nc = conditions_.size(), nb = boards_.size();
  const int w = images_.width, h = images_.height;
  const std::uint8_t* background = images_.background.data();
  EpochDetection out;
  out.counts.assign(nc, raw_);
  // Per (condition, image) and per image, summed in order afterwards.
  std::vector<std::uint8_t> edited(nc * static_cast<std::size_t>(n), 0);
  std::vector<std::int64_t> changed(static_cast<std::size_t>(n), 0),
      calls(static_cast<std::size_t>(n), 0), exact(static_cast<std::size_t>(n), 0);
  const SparseMask mask(w, h, threshold_);
  PredictChunks chunks(model, test, conditions_, positions_, threshold_);
  CropAnswers answers(nb);
  std::vector<bool> hard(nc);
  for (std::size_t c = 0; c < nc; ++c)
    hard[c] = conditions_[c].attenuated && !conditions_[c].soft();
  // Only the images where some crop differs from the background: elsewhere no mask changes
  // a crop's pixel, and every board keeps its raw answer.
  for (std::size_t f = 0; f < reach_.size(); f += kPredictChunk) {
    const std::size_t k = std::min<std::size_t>(kPredictChunk, reach_.size() - f);
    const std::span<const std::int64_t> chunk(reach_.data() + f, k);
    const std::vector<const float*> pred = chunks.predict_each(chunk, hard);
#pragma omp parallel
    {
      markers::MarkerDetector det;
      FrameScratch s;
#pragma omp for schedule(dynamic, 4)
      for (std::size_t j = 0; j < k; ++j) {
        const std::int64_t i = chunk[j];
        const auto u = static_cast<std::size_t>(i);
        const std::uint8_t* frame = images_.frame(i);
        for (std::size_t c = 0; c < nc; ++c) {
          if (!conditions_[c].attenuated || conditions_[c].soft()) continue;
          const float* p = pred[c] + j * train::kPixels;
          if (*std::max_element(p, p + train::kPixels) <= threshold_) continue;
          edited[c * static_cast<std::size_t>(n) + u] = 1;
          ExactMask vision_mask(p, w, h, threshold_, s.exact);
          int count = 0;
          for (std::size_t b = 0; b < nb; ++b) {
            const std::size_t kb = u * nb + b;
            const std::span<const std::uint32_t> px(crop_px_.data() + crop_begin_[kb],
                                                    crop_begin_[kb + 1] - crop_begin_[kb]);
            const BoardCrop& bc = boards_[b];
            const SparseMask::Cover cover = px.empty()
                                                ? SparseMask::Cover::None
                                                : mask.cover(p, bc.x0, bc.y0, bc.width, bc.height);
            if (cover == SparseMask::Cover::None ||
                (cover == SparseMask::Cover::Some && !mask.evaluate(p, px, vision_mask, s.bits))) {
              count += raw_found_[kb];
              continue;
            }
            ++changed[u];
            // Every changed pixel masked: the crop is the background's, whose answer is known.
            if (cover == SparseMask::Cover::All || all_set(s.bits, px.size())) {
              count += background_found_[b];
              continue;
            }
            const std::int64_t raw_class = crop_class_[kb];
            if (const std::optional<bool> known = answers.find(b, raw_class, s.bits)) {
              count += *known;
              continue;
            }
            s.crop.resize(static_cast<std::size_t>(bc.width) * bc.height);
            for (int y = 0; y < bc.height; ++y)
              std::memcpy(s.crop.data() + y * bc.width, frame + (bc.y0 + y) * w + bc.x0,
                          static_cast<std::size_t>(bc.width));
            for (std::size_t j = 0; j < px.size(); ++j)
              if (s.bits[j / 64] >> (j % 64) & 1) {
                const int y = static_cast<int>(px[j]) / w, x = static_cast<int>(px[j]) % w;
                s.crop[static_cast<std::size_t>((y - bc.y0) * bc.width + x - bc.x0)] =
                    background[px[j]];
              }
            const bool found = detect_in_crop(det, s.crop.data(), bc.width, bc);
            calls[u] += answers.add(b, raw_class, s.bits, found);
            count += found;
          }
          exact[u] += vision_mask.used();
          out.counts[c][u] = count;
        }
      }
    }
  }
  if (std::any_of(conditions_.begin(), conditions_.end(),
                  [](const Condition& c) { return c.soft(); }))
    measure_soft_crops(model, test, out, edited, changed, calls);
  for (std::size_t c = 0; c < nc; ++c)
    out.edited.push_back(std::count(edited.begin() + static_cast<std::ptrdiff_t>(c * n),
                                    edited.begin() + static_cast<std::ptrdiff_t>((c + 1) * n), 1));
  for (std::size_t u = 0; u < changed.size(); ++u) {
    out.changed += changed[u];
    out.detector_calls += calls[u];
    out.exact_masks += exact[u];
  }
  return out;
}

}  // namespace efference::attenuate
