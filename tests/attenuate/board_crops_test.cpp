// The board-crop path on a small generated DS1: every board is located on the threshold
// tile grid; the sparse mask is vision::attenuate's bit for bit; a sample's prediction does
// not depend on its batch; the path's counts are those
// of detecting every board's crop of every attenuated image (its skips and reuse change
// nothing) and the whole image's; a marker missing from the background sends the detector
// back to whole images.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "attenuate/epoch_detector.hpp"
#include "attenuate/small_ds1.hpp"
#include "attenuate/sparse_mask.hpp"
#include "core/rng.hpp"
#include "markers/detector.hpp"
#include "vision/attenuate.hpp"

namespace efference::attenuate {
namespace {

TEST(LocateBoards, OneCropPerMarkerOnTheTileGrid) {
  const DetectionImages d = load_detection_images(ds1().file);
  const std::vector<BoardCrop> crops = locate_boards(d.background.data(), d.width, d.height);
  ASSERT_EQ(crops.size(), static_cast<std::size_t>(markers::kNumMarkers));
  markers::MarkerDetector det;
  const auto found = det.detect(d.background.data(), d.width, d.height, d.width);
  for (std::size_t k = 0; k < crops.size(); ++k) {
    const BoardCrop& c = crops[k];
    EXPECT_EQ(c.id, static_cast<int>(k));
    EXPECT_EQ(c.x0 % 4, 0);
    EXPECT_EQ(c.y0 % 4, 0);
    EXPECT_TRUE(c.width % 4 == 0 || c.x0 + c.width == d.width);
    EXPECT_TRUE(c.height % 4 == 0 || c.y0 + c.height == d.height);
    EXPECT_LE(c.x0 + c.width, d.width);
    EXPECT_LE(c.y0 + c.height, d.height);
    for (const auto& p : found[k].corners) {
      EXPECT_GE(p[0] - c.x0, std::min<double>(kCropMarginPixels, p[0])) << k;
      EXPECT_GE(p[1] - c.y0, std::min<double>(kCropMarginPixels, p[1])) << k;
      EXPECT_GE(c.x0 + c.width - p[0], std::min<double>(kCropMarginPixels, d.width - p[0])) << k;
      EXPECT_GE(c.y0 + c.height - p[1], std::min<double>(kCropMarginPixels, d.height - p[1])) << k;
    }
    EXPECT_TRUE(detect_in_crop(det, d.background.data() + c.y0 * d.width + c.x0, d.width, c));
  }
}

TEST(SparseMask, BitsAreVisionsMask) {
  constexpr int w = 320, h = 240;
  // Every pixel differs between frame and background, so vision's image shows every bit.
  const std::vector<std::uint8_t> frame(w * h, 0), background(w * h, 255);
  std::vector<std::uint8_t> ref(w * h);
  ExactMask::Scratch scratch;
  std::vector<float> up(w * h);
  std::vector<std::uint32_t> all(w * h);
  for (std::uint32_t p = 0; p < all.size(); ++p) all[p] = p;
  Rng rng(5, "sparse-mask-test");
  int exact_used = 0;
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<float> pred(1024);
    // Signed (a leaky output) and of several scales.
    const double scale = std::pow(10.0, -trial % 3);
    for (float& v : pred) v = static_cast<float>(scale * (rng.uniform() - 0.3));
    vision::resize_bilinear(pred.data(), 32, 32, up.data(), w, h);
    // Odd trials put the threshold on a resized value: bits at the threshold itself.
    const float thr = trial % 2 ? up[static_cast<std::size_t>(trial) * 9973 % up.size()]
                                : static_cast<float>(0.3 * scale);
    vision::attenuate(frame.data(), background.data(), w, h, pred.data(), thr, ref.data());
    const SparseMask mask(w, h, thr);
    ExactMask exact(pred.data(), w, h, thr, scratch);
    std::vector<std::uint64_t> bits;
    const bool any = mask.evaluate(pred.data(), all, exact, bits);
    bool ref_any = false;
    for (std::uint32_t p = 0; p < all.size(); ++p) {
      ASSERT_EQ(static_cast<bool>(bits[p / 64] >> (p % 64) & 1), ref[p] == 255)
          << "trial " << trial << " pixel " << p;
      ref_any |= ref[p] == 255;
    }
    EXPECT_EQ(any, ref_any);
    exact_used += exact.used();
    // A subset gives the subset's bits, packed from bit 0.
    const std::vector<std::uint32_t> some = {7, 320 * 100 + 5, 320 * 239 + 319};
    ExactMask exact2(pred.data(), w, h, thr, scratch);
    mask.evaluate(pred.data(), some, exact2, bits);
    ASSERT_EQ(bits.size(), 1u);
    for (std::size_t j = 0; j < some.size(); ++j)
      EXPECT_EQ(static_cast<bool>(bits[0] >> j & 1), ref[some[j]] == 255);
    EXPECT_EQ(bits[0] >> some.size(), 0u);
  }
  EXPECT_GT(exact_used, 0);  // the thresholds on resized values needed vision's own bits
}

// cover() names a rectangle's mask only where every bit of evaluate() agrees.
TEST(SparseMask, CoverAgreesWithEveryBit) {
  constexpr int w = 320, h = 240;
  Rng rng(9, "sparse-mask-cover");
  ExactMask::Scratch scratch;
  std::vector<std::uint64_t> bits;
  int none = 0, all = 0, some = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<float> pred(1024);
    // Smooth fields (a gradient plus a little noise) so that rectangles fall wholly on
    // either side of the threshold as well as across it.
    const double gx = rng.uniform() - 0.5, gy = rng.uniform() - 0.5;
    for (std::size_t k = 0; k < pred.size(); ++k) {
      const double r = static_cast<double>(k / 32) - 16, c = static_cast<double>(k % 32) - 16;
      pred[k] = static_cast<float>(0.01 * (gx * c + gy * r) + 1e-4 * rng.uniform());
    }
    const float thr = static_cast<float>(0.05 * (rng.uniform() - 0.5));
    const int x0 = static_cast<int>(rng.uniform() * 240),
              y0 = static_cast<int>(rng.uniform() * 160);
    const int rw = 8 + static_cast<int>(rng.uniform() * 72),
              rh = 8 + static_cast<int>(rng.uniform() * 72);
    std::vector<std::uint32_t> px;
    for (int y = y0; y < y0 + rh; ++y)
      for (int x = x0; x < x0 + rw; ++x) px.push_back(static_cast<std::uint32_t>(y * w + x));
    const SparseMask mask(w, h, thr);
    ExactMask exact(pred.data(), w, h, thr, scratch);
    mask.evaluate(pred.data(), px, exact, bits);
    std::size_t set = 0;
    for (std::uint64_t word : bits) set += static_cast<std::size_t>(__builtin_popcountll(word));
    switch (mask.cover(pred.data(), x0, y0, rw, rh)) {
      case SparseMask::Cover::None:
        EXPECT_EQ(set, 0u) << "trial " << trial;
        ++none;
        break;
      case SparseMask::Cover::All:
        EXPECT_EQ(set, px.size()) << "trial " << trial;
        ++all;
        break;
      case SparseMask::Cover::Some:
        ++some;
        break;
    }
  }
  EXPECT_GT(none, 0);
  EXPECT_GT(all, 0);
  EXPECT_GT(some, 0);
}

// A band of rows is the whole resize's, bit for bit.
TEST(SparseMask, RowsOfTheResizeAreTheWholeResizes) {
  constexpr int w = 320, h = 240;
  Rng rng(11, "resize-rows");
  std::vector<float> pred(1024), whole(w * h), rows(w * h);
  for (float& v : pred) v = static_cast<float>(rng.uniform() - 0.3);
  vision::resize_bilinear(pred.data(), 32, 32, whole.data(), w, h);
  for (const auto& [y0, y1] : {std::pair{0, 1}, std::pair{37, 90}, std::pair{239, 240}}) {
    vision::resize_bilinear_rows(pred.data(), 32, 32, rows.data(), w, h, y0, y1);
    EXPECT_EQ(std::memcmp(rows.data(), whole.data() + y0 * w,
                          static_cast<std::size_t>((y1 - y0) * w) * sizeof(float)),
              0)
        << y0;
  }
}

// The crop path predicts only some images, in batches of its own: it relies on a sample's
// prediction not depending on the other samples of its batch.
TEST(BoardCrops, APredictionIsTheSameInAnyBatch) {
  const train::SampleSet test = scaled_test();
  nn::Model model(nn::ModelOptions::as_coded(), 4);
  const int n = static_cast<int>(test.count);
  std::vector<float> all(static_cast<std::size_t>(n) * 1024), some(all.size());
  train::BatchBuffer buf(n);
  const std::array<float, 3> ws = weight_sets()[3];
  for (const std::array<float, 3>* w : {static_cast<const std::array<float, 3>*>(nullptr), &ws}) {
    model.predict(buf.range(test, 0, n), all.data(), nullptr, w);
    const std::vector<std::int64_t> idx = {n - 1, 3, 4, 11, 0};
    model.predict(buf.gather(test, idx), some.data(), nullptr, w);
    for (std::size_t j = 0; j < idx.size(); ++j)
      EXPECT_EQ(
          std::memcmp(some.data() + j * 1024, all.data() + idx[j] * 1024, 1024 * sizeof(float)), 0)
          << "sample " << idx[j];
  }
}

// The crop path's counts, against detecting every board's crop of every attenuated image
// and against detecting the whole attenuated image.
void expect_crop_counts_exact(float threshold, std::int64_t& changed, std::int64_t& reused) {
  const DetectionImages d = load_detection_images(ds1().file);
  const train::SampleSet test = scaled_test();
  nn::Model model(nn::ModelOptions::paper(), 7);  // a fresh output is alive on most pixels
  const EpochDetector det(d, paper_conditions(), threshold);
  ASSERT_EQ(det.path(), DetectionPath::BoardCrops) << det.fallback_reason();
  const EpochDetection got = det.measure(model, test);
  const EpochDetection whole =
      EpochDetector(d, paper_conditions(), threshold, DetectionPath::WholeImage)
          .measure(model, test);
  markers::MarkerDetector ref;
  std::vector<std::uint8_t> img(static_cast<std::size_t>(d.width) * d.height);
  std::vector<float> pred(static_cast<std::size_t>(d.count) * 1024);
  train::BatchBuffer buf(static_cast<int>(d.count));
  for (std::size_t c = 0; c < det.conditions().size(); ++c) {
    const Condition& cond = det.conditions()[c];
    if (cond.attenuated)
      model.predict(buf.range(test, 0, static_cast<int>(d.count)), pred.data(), nullptr,
                    cond.weights ? &*cond.weights : nullptr);
    for (std::int64_t i = 0; i < d.count; ++i) {
      const float* p = pred.data() + i * 1024;
      if (cond.attenuated)
        vision::attenuate(d.frame(i), d.background.data(), d.width, d.height, p, threshold,
                          img.data());
      else
        std::copy(d.frame(i), d.frame(i) + img.size(), img.begin());
      int count = 0;
      for (const BoardCrop& b : det.boards())
        count += detect_in_crop(ref, img.data() + b.y0 * d.width + b.x0, d.width, b);
      const auto u = static_cast<std::size_t>(i);
      EXPECT_EQ(got.counts[c][u], count) << cond.name << " image " << i;
      EXPECT_EQ(got.counts[c][u], whole.counts[c][u]) << cond.name << " image " << i;
    }
  }
  changed += got.changed;
  reused += got.changed - got.detector_calls;
}

TEST(BoardCrops, CountsAreEveryCropsAndTheWholeImages) {
  // A fresh model's output spans about 0..0.03: the thresholds give masks from nearly whole
  // frames to patches, so crops are changed, partly changed and left alone.
  std::int64_t changed = 0, reused = 0;
  for (float thr : {nn::kReferenceMaskThreshold, 0.01f, 0.02f}) {
    SCOPED_TRACE(thr);
    expect_crop_counts_exact(thr, changed, reused);
  }
  EXPECT_GT(changed, 0);
  EXPECT_GT(reused, 0);  // crops changed alike under two conditions were detected once
}

TEST(BoardCrops, RawCropCountsAreTheWholeImages) {
  const DetectionImages d = load_detection_images(ds1().file);
  const EpochDetector det(d, paper_conditions());
  ASSERT_EQ(det.path(), DetectionPath::BoardCrops) << det.fallback_reason();
  EXPECT_EQ(det.raw_counts(), det.whole_image_raw_counts());
  EXPECT_EQ(det.raw_crop_agreement(), d.count);
}

TEST(BoardCrops, AMarkerMissingFromTheBackgroundMeansWholeImages) {
  DetectionImages d = load_detection_images(ds1().file);
  const BoardCrop b4 = locate_boards(d.background.data(), d.width, d.height)[4];
  // Board 4 painted over with the table in the background only: the frames still show it.
  const std::uint8_t table = d.background[static_cast<std::size_t>(b4.y0) * d.width + b4.x0];
  for (int y = b4.y0; y < b4.y0 + b4.height; ++y)
    std::fill_n(d.background.begin() + y * d.width + b4.x0, b4.width, table);
  const EpochDetector det(d, paper_conditions());
  EXPECT_EQ(det.path(), DetectionPath::WholeImage);
  EXPECT_NE(det.fallback_reason().find("marker(s) 4 detected in raw frames"), std::string::npos)
      << det.fallback_reason();
  EXPECT_EQ(det.raw_counts(), det.whole_image_raw_counts());
}

}  // namespace
}  // namespace efference::attenuate
