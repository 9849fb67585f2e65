// Attenuation and detection on a small generated DS1: the test images are the trainer's test
// part; on the whole-image path raw counts are the detector's and the skip of unedited
// images changes no count (checked against attenuating and detecting every image); on both
// paths the two extreme thresholds give the raw and the background counts and the result
// does not depend on the thread count. board_crops_test.cpp checks the board-crop path
// against whole-image detection.
#include <gtest/gtest.h>
#include <omp.h>

#include "attenuate/epoch_detector.hpp"
#include "attenuate/small_ds1.hpp"
#include "core/error.hpp"
#include "data/dataset.hpp"
#include "markers/detector.hpp"
#include "train/loader.hpp"
#include "vision/attenuate.hpp"

namespace efference::attenuate {
namespace {

TEST(DetectionImages, AreTheTrainersTestPart) {
  const DetectionImages d = load_detection_images(ds1().file);
  const train::SampleSet t = train::load_part(ds1().file, train::Part::Test);
  ASSERT_EQ(d.count, t.count);
  EXPECT_EQ(d.count, 20);
  const data::Samples tail = data::read_samples(ds1().file, 400 - d.count, d.count, true);
  EXPECT_EQ(d.frames, tail.image_hi);
  EXPECT_EQ(d.background, data::read_background(ds1().file).image_hi);
}

TEST(Conditions, ParseAndReject) {
  EXPECT_FALSE(parse_condition("raw", "x").attenuated);
  EXPECT_FALSE(parse_condition("MIW", "x").weights.has_value());
  const Condition ws3 = parse_condition("WS3", "x");
  ASSERT_TRUE(ws3.weights.has_value());
  EXPECT_FLOAT_EQ((*ws3.weights)[1], 0.1f);
  EXPECT_EQ(paper_conditions().size(), 8u);
  try {
    parse_condition("WS6", "job.toml:4");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("job.toml:4: condition 'WS6'"), std::string::npos);
  }
}

TEST(EpochDetector, SkippingUneditedImagesChangesNoCount) {
  const DetectionImages d = load_detection_images(ds1().file);
  const train::SampleSet test = scaled_test();
  nn::Model model(nn::ModelOptions::paper(), 7);  // a fresh output is alive on some pixels
  const EpochDetector det(d, paper_conditions(), nn::kReferenceMaskThreshold,
                          DetectionPath::WholeImage);
  ASSERT_EQ(det.path(), DetectionPath::WholeImage);
  markers::MarkerDetector ref;
  // Raw counts are the detector's.
  long raw_sum = 0;
  for (std::int64_t i = 0; i < d.count; ++i) {
    const int c = ref.count(d.frame(i), d.width, d.height, d.width);
    EXPECT_EQ(det.raw_counts()[static_cast<std::size_t>(i)], c) << i;
    raw_sum += c;
  }
  EXPECT_GT(raw_sum, 0);
  const EpochDetection got = det.measure(model, test);
  ASSERT_EQ(got.mean_markers.size(), 8u);
  EXPECT_DOUBLE_EQ(got.mean_markers[0], static_cast<double>(raw_sum) / d.count);
  EXPECT_EQ(got.edited[0], 0);
  // Every image attenuated and detected, no skipping.
  train::BatchBuffer buf(static_cast<int>(d.count));
  std::vector<float> pred(static_cast<std::size_t>(d.count) * 1024);
  std::vector<std::uint8_t> img(static_cast<std::size_t>(d.width) * d.height);
  std::int64_t edited_any = 0;
  for (std::size_t c = 1; c < 8; ++c) {
    const Condition& cond = det.conditions()[c];
    model.predict(buf.range(test, 0, static_cast<int>(d.count)), pred.data(), nullptr,
                  cond.weights ? &*cond.weights : nullptr);
    long sum = 0;
    for (std::int64_t i = 0; i < d.count; ++i) {
      vision::attenuate(d.frame(i), d.background.data(), d.width, d.height, pred.data() + i * 1024,
                        nn::kReferenceMaskThreshold, img.data());
      sum += ref.count(img.data(), d.width, d.height, d.width);
    }
    EXPECT_DOUBLE_EQ(got.mean_markers[c], static_cast<double>(sum) / d.count) << cond.name;
    long per_image = 0;
    for (int v : got.counts[c]) per_image += v;
    EXPECT_EQ(per_image, sum) << cond.name;
    edited_any += got.edited[c];
  }
  EXPECT_GT(edited_any, 0);  // the comparison exercised attenuated images, not only skips
}

class BothPaths : public ::testing::TestWithParam<DetectionPath> {};

TEST_P(BothPaths, ExtremeThresholdsGiveRawAndBackgroundCounts) {
  const DetectionImages d = load_detection_images(ds1().file);
  const train::SampleSet test = scaled_test();
  nn::Model model(nn::ModelOptions::as_coded(), 2);
  markers::MarkerDetector ref;
  const int background = ref.count(d.background.data(), d.width, d.height, d.width);
  EXPECT_EQ(background, markers::kNumMarkers);
  // Nothing above 1e9: every attenuated condition is the raw count, nothing edited.
  const EpochDetector high(d, paper_conditions(), 1e9f, GetParam());
  ASSERT_EQ(high.path(), GetParam()) << high.fallback_reason();
  const EpochDetection none = high.measure(model, test);
  for (std::size_t c = 1; c < 8; ++c) {
    EXPECT_DOUBLE_EQ(none.mean_markers[c], none.mean_markers[0]);
    EXPECT_EQ(none.counts[c], high.raw_counts());
    EXPECT_EQ(none.edited[c], 0);
  }
  EXPECT_EQ(none.detector_calls, 0);
  // Everything above -1 (ReLU outputs are >= 0): every image becomes the background.
  const EpochDetector low(d, paper_conditions(), -1.f, GetParam());
  const EpochDetection all = low.measure(model, test);
  for (std::size_t c = 1; c < 8; ++c) {
    EXPECT_DOUBLE_EQ(all.mean_markers[c], background);
    EXPECT_EQ(all.edited[c], low.predicted_images());
  }
  EXPECT_GT(low.predicted_images(), 0);
  EXPECT_GT(all.changed, 0);
  // Every changed pixel masked: each changed crop is the background's own, detected once per
  // board when the detector is made, never again.
  if (GetParam() == DetectionPath::BoardCrops) {
    EXPECT_EQ(all.detector_calls, 0);
  }
}

TEST_P(BothPaths, SameCountsForOneAndTwoThreads) {
  const DetectionImages d = load_detection_images(ds1().file);
  const train::SampleSet test = scaled_test();
  nn::Model model(nn::ModelOptions::paper(), 11);
  const EpochDetector det(d, paper_conditions(), nn::kReferenceMaskThreshold, GetParam());
  ASSERT_EQ(det.path(), GetParam()) << det.fallback_reason();
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const EpochDetection one = det.measure(model, test);
  omp_set_num_threads(2);
  const EpochDetection two = det.measure(model, test);
  omp_set_num_threads(before);
  EXPECT_EQ(one.counts, two.counts);
  EXPECT_EQ(one.mean_markers, two.mean_markers);
  EXPECT_EQ(one.edited, two.edited);
  EXPECT_EQ(one.changed, two.changed);
  EXPECT_EQ(one.detector_calls, two.detector_calls);
  EXPECT_GT(one.detector_calls, 0);  // the threads shared real detection work
}

INSTANTIATE_TEST_SUITE_P(Paths, BothPaths,
                         ::testing::Values(DetectionPath::WholeImage, DetectionPath::BoardCrops),
                         [](const auto& info) {
                           return info.param == DetectionPath::WholeImage ? "WholeImage"
                                                                          : "BoardCrops";
                         });

TEST(EpochDetector, RejectsATestSetOfAnotherSize) {
  const DetectionImages d = load_detection_images(ds1().file);
  train::SampleSet test = scaled_test();
  test.resize(test.count - 1);
  nn::Model model(nn::ModelOptions::paper(), 1);
  EXPECT_THROW(EpochDetector(d, paper_conditions()).measure(model, test), std::invalid_argument);
}

}  // namespace
}  // namespace efference::attenuate
