// Each condition's own mask and prediction error: condition_masks against a plain count over
// predict()'s output, one condition at a time, on a synthetic test set with arm cells.
#include <gtest/gtest.h>

#include <cmath>

#include "attenuate/condition_masks.hpp"
#include "core/rng.hpp"

namespace efference::attenuate {
namespace {

train::SampleSet synthetic_set(std::int64_t n, bool arm) {
  train::SampleSet s;
  s.resize(n, true);
  Rng rng(5, "condition_masks_test");
  for (auto& v : s.image) v = static_cast<std::uint8_t>(rng.uniform(0, 255));
  for (auto& v : s.joints) v = static_cast<float>(rng.uniform(0, 1));
  for (auto& v : s.commands) v = static_cast<float>(rng.uniform(0, 1));
  for (std::size_t i = 0; i < s.flow.size(); ++i) {
    s.flow[i] = rng.uniform(0, 1) < 0.3 ? static_cast<float>(rng.uniform(0, 0.05)) : 0.f;
    s.source[i] = arm && s.flow[i] > 0.02f ? 1 : 0;
  }
  return s;
}

// The four measures of one weighting, counted directly over predict()'s output.
ConditionMask reference(nn::Model& model, const train::SampleSet& test,
                        const std::array<float, 3>* weights, float threshold) {
  train::BatchBuffer buf(static_cast<int>(test.count));
  const nn::Batch b = buf.range(test, 0, static_cast<int>(test.count));
  std::vector<float> p(static_cast<std::size_t>(test.count) * train::kPixels);
  model.predict(b, p.data(), nullptr, weights);
  double se = 0;
  std::int64_t m = 0, t = 0, both = 0, arm = 0, arm_m = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool pm = p[i] > threshold, tm = test.flow[i] > threshold;
    se += (static_cast<double>(p[i]) - test.flow[i]) * (static_cast<double>(p[i]) - test.flow[i]);
    m += pm, t += tm, both += pm && tm;
    if (test.source[i] == 1) arm += 1, arm_m += pm;
  }
  ConditionMask r;
  const double n = static_cast<double>(p.size());
  r.main_masked = m / n;
  r.val_main = se / n;
  r.flow_iou = static_cast<double>(both) / static_cast<double>(m + t - both);
  if (arm > 0) r.arm_iou = static_cast<double>(arm_m) / static_cast<double>(m + arm - arm_m);
  return r;
}

TEST(ConditionMasks, EachConditionIsCountedOnItsOwnPrediction) {
  const train::SampleSet test = synthetic_set(300, true);  // two chunks of 256
  nn::Model model(nn::ModelOptions::paper(), 7);
  std::vector<Condition> conds = paper_conditions();
  for (const Condition& c : soft_conditions()) conds.push_back(c);
  const float threshold = 0.001f;
  const auto got = condition_masks(model, test, conds, threshold);
  ASSERT_EQ(got.size(), conds.size());
  EXPECT_FALSE(got[0].has_value());  // raw has no mask
  std::vector<double> shares;
  for (std::size_t c = 1; c < conds.size(); ++c) {
    ASSERT_TRUE(got[c].has_value()) << conds[c].name;
    const ConditionMask want =
        reference(model, test, conds[c].weights ? &*conds[c].weights : nullptr, threshold);
    EXPECT_DOUBLE_EQ(got[c]->main_masked, want.main_masked) << conds[c].name;
    EXPECT_DOUBLE_EQ(got[c]->flow_iou, want.flow_iou) << conds[c].name;
    ASSERT_TRUE(got[c]->arm_iou.has_value());
    EXPECT_DOUBLE_EQ(*got[c]->arm_iou, *want.arm_iou) << conds[c].name;
    EXPECT_NEAR(got[c]->val_main, want.val_main, 1e-12 * want.val_main) << conds[c].name;
    shares.push_back(got[c]->main_masked);
  }
  // The weightings give different masks (a fresh model's output is alive on some cells), so
  // a row is not MIW's copied; the soft ones are MIW's exactly.
  EXPECT_NE(shares[0], shares[1]);
  EXPECT_GT(shares[0], 0.0);
  EXPECT_LT(shares[0], 1.0);
  EXPECT_EQ(got[conds.size() - 1]->main_masked, got[1]->main_masked);
  EXPECT_EQ(got[conds.size() - 1]->val_main, got[1]->val_main);
}

TEST(ConditionMasks, NoArmCellsNoArmIouAndAThresholdAboveEverything) {
  const train::SampleSet test = synthetic_set(40, false);
  nn::Model model(nn::ModelOptions::paper(), 7);
  const auto got = condition_masks(model, test, paper_conditions(), 1e6f);
  for (std::size_t c = 1; c < got.size(); ++c) {
    EXPECT_FALSE(got[c]->arm_iou.has_value());
    EXPECT_EQ(got[c]->main_masked, 0.0);
    EXPECT_EQ(got[c]->flow_iou, 0.0);  // both masks empty
  }
  std::vector<metrics::MetricRow> rows;
  append_mask_rows(*got[1], {"1", 0, 2, 3, "MIW", "", 0}, rows);
  ASSERT_EQ(rows.size(), 3u);  // no arm_iou row
  EXPECT_EQ(rows[0].metric, "main_masked");
  EXPECT_EQ(rows[2].metric, "val_main");
  EXPECT_EQ(rows[2].condition, "MIW");
  EXPECT_EQ(rows[2].run, 2);
}

}  // namespace
}  // namespace efference::attenuate
