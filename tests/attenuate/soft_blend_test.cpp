// The soft conditions (soft_blend.hpp): soft_poisson of a constant background into a
// constant frame is that constant inside the mask, with a residual below 1e-8; an empty mask
// leaves the frame; solving only the regions that reach some pixels gives those pixels the
// whole image's bytes; soft_weighted at weight 0 and 1 is the frame and the background. On a
// small DS1 both detection paths give the same soft counts, adding the soft conditions
// changes no paper condition's count, and 1 and 2 threads give the same result.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "attenuate/epoch_detector.hpp"
#include "attenuate/small_ds1.hpp"
#include "attenuate/soft_blend.hpp"
#include "core/rng.hpp"
#include "vision/attenuate.hpp"

namespace efference::attenuate {
namespace {

constexpr int kW = 320, kH = 240;
constexpr std::size_t kN = static_cast<std::size_t>(kW) * kH;

const Condition& poisson() {
  static const Condition c = parse_condition("soft_poisson", "test");
  return c;
}
const Condition& weighted() {
  static const Condition c = parse_condition("soft_weighted", "test");
  return c;
}

// A 32x32 prediction above the threshold on the cells [x0, x1) x [y0, y1), 0 elsewhere.
std::vector<float> block_prediction(int x0, int x1, int y0, int y1, float v = 0.05f) {
  std::vector<float> p(1024, 0.0f);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) p[static_cast<std::size_t>(y * 32 + x)] = v;
  return p;
}

std::vector<std::uint8_t> mask_of(const std::vector<float>& pred, float threshold) {
  std::vector<float> up(kN);
  vision::resize_bilinear(pred.data(), 32, 32, up.data(), kW, kH);
  std::vector<std::uint8_t> m(kN);
  for (std::size_t i = 0; i < kN; ++i) m[i] = up[i] > threshold;
  return m;
}

std::vector<std::uint8_t> texture(std::uint64_t seed) {
  std::vector<std::uint8_t> t(kN);
  Rng rng(seed, "soft-test");
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      t[static_cast<std::size_t>(y) * kW + x] = static_cast<std::uint8_t>(std::clamp(
          128 + 60 * std::sin((0.1 + 0.03 * seed) * x) * std::cos(0.17 * y) + 20 * rng.uniform(),
          0.0, 255.0));
  return t;
}

TEST(SoftPoisson, AConstantBackgroundIntoAConstantFrameIsThatConstantInsideTheMask) {
  const std::uint8_t c = 97;
  const auto pred = block_prediction(10, 18, 8, 16);
  const auto mask = mask_of(pred, nn::kReferenceMaskThreshold);
  // The frame shows an object inside the mask over the constant c; the background is c.
  std::vector<std::uint8_t> frame(kN, c), background(kN, c), out(kN);
  const auto tex = texture(1);
  std::int64_t inside = 0, object = 0;
  for (std::size_t p = 0; p < kN; ++p) {
    inside += mask[p];
    const int x = static_cast<int>(p % kW), y = static_cast<int>(p / kW);
    if (x >= 110 && x < 170 && y >= 70 && y < 110) {
      ASSERT_TRUE(mask[p]) << "the object must lie inside the mask";
      frame[p] = tex[p];
      object += tex[p] != c;
    }
  }
  ASSERT_GT(object, 1000);
  SoftScratch s;
  SoftStats st;
  EXPECT_TRUE(soft_attenuate(poisson(), frame.data(), background.data(), kW, kH, pred.data(),
                             nn::kReferenceMaskThreshold, out.data(), s, &st));
  EXPECT_EQ(st.regions, 1);
  EXPECT_EQ(st.unknowns, inside);
  EXPECT_LT(st.max_residual, 1e-8);
  for (std::size_t p = 0; p < kN; ++p) ASSERT_EQ(out[p], c) << "pixel " << p;
}

TEST(SoftPoisson, TheSolveOfATexturedFrameHasAResidualBelow1e8) {
  const auto frame = texture(2), background = texture(3);
  // Two separate regions and one at the image border.
  auto pred = block_prediction(3, 9, 4, 12);
  for (int y = 20; y < 32; ++y)
    for (int x = 22; x < 32; ++x) pred[static_cast<std::size_t>(y * 32 + x)] = 0.03f;
  std::vector<std::uint8_t> out(kN);
  SoftScratch s;
  SoftStats st;
  soft_attenuate(poisson(), frame.data(), background.data(), kW, kH, pred.data(),
                 nn::kReferenceMaskThreshold, out.data(), s, &st);
  EXPECT_EQ(st.regions, 2);
  EXPECT_GT(st.unknowns, 10000);
  EXPECT_GT(st.max_residual, 0);
  EXPECT_LT(st.max_residual, 1e-8);
  // Outside the mask the frame is kept; inside, something else than a paste.
  const auto mask = mask_of(pred, nn::kReferenceMaskThreshold);
  std::int64_t pasted = 0, inside = 0;
  for (std::size_t p = 0; p < kN; ++p) {
    if (!mask[p]) {
      ASSERT_EQ(out[p], frame[p]);
    }
    inside += mask[p];
    pasted += mask[p] && out[p] == background[p];
  }
  EXPECT_LT(pasted, inside / 2);
}

TEST(SoftAttenuation, AnEmptyMaskLeavesTheImage) {
  const auto frame = texture(4), background = texture(5);
  std::vector<float> pred(1024, 0.0f);
  pred[500] = nn::kReferenceMaskThreshold;  // at the threshold: not above it
  for (const Condition* c : {&poisson(), &weighted()}) {
    std::vector<std::uint8_t> out(kN, 0);
    SoftScratch s;
    SoftStats st;
    EXPECT_FALSE(soft_attenuate(*c, frame.data(), background.data(), kW, kH, pred.data(),
                                nn::kReferenceMaskThreshold, out.data(), s, &st))
        << c->name;
    EXPECT_EQ(out, frame) << c->name;
    EXPECT_EQ(st.unknowns, 0);
  }
}

// The board-crop path solves only the regions that reach a crop: those pixels get the bytes
// of the whole image's solve, and the regions left out keep the frame.
TEST(SoftPoisson, SolvingOnlyTheWantedRegionsIsExactThere) {
  const auto frame = texture(6), background = texture(7);
  auto pred = block_prediction(2, 8, 2, 8);
  for (int y = 18; y < 26; ++y)
    for (int x = 16; x < 30; ++x) pred[static_cast<std::size_t>(y * 32 + x)] = 0.02f;
  std::vector<std::uint8_t> whole(kN), part(kN), wanted(kN, 0);
  // A crop that sees the second region only.
  for (int y = 180; y < 200; ++y)
    for (int x = 200; x < 240; ++x) wanted[static_cast<std::size_t>(y) * kW + x] = 1;
  SoftScratch s;
  SoftStats all, some;
  soft_attenuate(poisson(), frame.data(), background.data(), kW, kH, pred.data(),
                 nn::kReferenceMaskThreshold, whole.data(), s, &all);
  soft_attenuate(poisson(), frame.data(), background.data(), kW, kH, pred.data(),
                 nn::kReferenceMaskThreshold, part.data(), s, &some, wanted.data());
  EXPECT_EQ(all.regions, 2);
  EXPECT_EQ(some.regions, 1);
  std::int64_t solved = 0;
  for (std::size_t p = 0; p < kN; ++p) {
    if (p / kW >= 100) {  // the second region's rows: solved in both
      ASSERT_EQ(part[p], whole[p]) << "pixel " << p;
      solved += part[p] != frame[p];
    } else {
      ASSERT_EQ(part[p], frame[p]) << "pixel " << p << " (region left out)";
    }
  }
  EXPECT_GT(solved, 1000);
}

TEST(SoftWeighted, WeightZeroIsTheFrameAndOneTheBackground) {
  const auto frame = texture(8), background = texture(9);
  const float t = nn::kReferenceMaskThreshold, s = kSoftScale;
  std::vector<std::uint8_t> out(kN);
  // Weight 0: at or below the threshold (outside the mask) and negative predictions.
  for (float v : {-1.0f, 0.0f, t}) {
    const std::vector<float> up(kN, v);
    weighted_blend(frame.data(), background.data(), up.data(), kN, t, s, out.data());
    EXPECT_EQ(out, frame) << v;
  }
  // Weight 1: at the scale and above.
  for (float v : {s, 2 * s, 1e6f}) {
    const std::vector<float> up(kN, v);
    weighted_blend(frame.data(), background.data(), up.data(), kN, t, s, out.data());
    EXPECT_EQ(out, background) << v;
  }
  // Half way: the rounded mean.
  const std::vector<float> up(kN, t + 0.5f * (s - t));
  weighted_blend(frame.data(), background.data(), up.data(), kN, t, s, out.data());
  for (std::size_t p = 0; p < kN; p += 97)
    EXPECT_NEAR(out[p], 0.5 * (frame[p] + background[p]), 0.51) << p;
  // Through soft_attenuate: a prediction of the scale everywhere is the background.
  const std::vector<float> pred(1024, s);
  SoftScratch sc;
  EXPECT_TRUE(soft_attenuate(weighted(), frame.data(), background.data(), kW, kH, pred.data(), t,
                             out.data(), sc));
  EXPECT_EQ(out, background);
}

std::vector<Condition> with_soft() {
  std::vector<Condition> c = paper_conditions();
  for (const Condition& s : soft_conditions()) c.push_back(s);
  return c;
}

// threshold 0.02 on a fresh model (output about 0..0.03) gives patches, not whole frames.
constexpr float kPatchThreshold = 0.02f;

TEST(SoftConditions, BothPathsAndThePaperConditionsCountsAgree) {
  const DetectionImages d = load_detection_images(ds1().file);
  const train::SampleSet test = scaled_test();
  nn::Model model(nn::ModelOptions::paper(), 7);
  std::vector<Condition> conds = with_soft();
  conds.back().soft_scale = 0.025f;
  const EpochDetector crops(d, conds, kPatchThreshold);
  ASSERT_EQ(crops.path(), DetectionPath::BoardCrops) << crops.fallback_reason();
  const EpochDetection got = crops.measure(model, test);
  const EpochDetection whole =
      EpochDetector(d, conds, kPatchThreshold, DetectionPath::WholeImage).measure(model, test);
  const EpochDetection paper =
      EpochDetector(d, paper_conditions(), kPatchThreshold).measure(model, test);
  ASSERT_EQ(got.counts.size(), 10u);
  for (std::size_t c = 0; c < conds.size(); ++c) {
    EXPECT_EQ(got.counts[c], whole.counts[c]) << conds[c].name;
    // Edited images are of the predicted ones: the crop path predicts every image only for
    // the soft conditions.
    if (conds[c].soft()) {
      EXPECT_EQ(got.edited[c], whole.edited[c]) << conds[c].name;
      EXPECT_EQ(got.edited[c], whole.edited[1]) << "MIW's mask";
    }
    if (c < paper.counts.size()) {
      EXPECT_EQ(got.counts[c], paper.counts[c]) << conds[c].name;
    }
  }
  EXPECT_GT(got.edited[8], 0);
  EXPECT_GT(got.soft.regions, 0);
  EXPECT_LT(got.soft.max_residual, 1e-8);
  EXPECT_LT(whole.soft.max_residual, 1e-8);
  EXPECT_GE(whole.soft.regions, got.soft.regions);  // the crops need at most every region
  // The soft images were detected, not all reused from the raw answers.
  EXPECT_GT(got.detector_calls, paper.detector_calls);
}

TEST(SoftConditions, OneAndTwoThreadsGiveTheSameCounts) {
  const DetectionImages d = load_detection_images(ds1().file);
  const train::SampleSet test = scaled_test();
  nn::Model model(nn::ModelOptions::paper(), 7);
  const int before = omp_get_max_threads();
  for (DetectionPath path : {DetectionPath::BoardCrops, DetectionPath::WholeImage}) {
    const EpochDetector det(d, with_soft(), kPatchThreshold, path);
    omp_set_num_threads(1);
    const EpochDetection one = det.measure(model, test);
    omp_set_num_threads(2);
    const EpochDetection two = det.measure(model, test);
    omp_set_num_threads(before);
    EXPECT_EQ(one.counts, two.counts);
    EXPECT_EQ(one.mean_markers, two.mean_markers);
    EXPECT_EQ(one.soft.regions, two.soft.regions);
    EXPECT_EQ(one.soft.unknowns, two.soft.unknowns);
    EXPECT_EQ(one.soft.max_residual, two.soft.max_residual);
  }
}

}  // namespace
}  // namespace efference::attenuate
