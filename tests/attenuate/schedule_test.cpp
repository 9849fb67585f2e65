// The time-varying weightings (schedule.hpp): a sequence's places from the episode indices; a
// ramp over the small DS1's test sequence starts at WSa and ends at WSb, its predictions
// there bit for bit the fixed sets', and so are its counts and masks; the switch rule on
// constructed predictions, and each switch sample as the MIW prediction picks it; names.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstring>
#include <numeric>

#include "attenuate/condition_masks.hpp"
#include "attenuate/epoch_detector.hpp"
#include "attenuate/schedule.hpp"
#include "attenuate/small_ds1.hpp"
#include "core/error.hpp"
#include "metrics/metrics.hpp"

namespace efference::attenuate {
namespace {

constexpr std::size_t kPx = train::kPixels;

std::vector<Condition> conditions(const std::vector<std::string>& names) {
  std::vector<Condition> c;
  for (const std::string& n : names) c.push_back(parse_condition(n, "schedule_test"));
  return c;
}

// Every condition's prediction of the whole test set, through ConditionPredictor.
std::vector<std::vector<float>> predict_all(nn::Model& model, const train::SampleSet& test,
                                            const std::vector<Condition>& conds,
                                            std::span<const double> positions, float threshold) {
  train::BatchBuffer buf(static_cast<int>(test.count));
  const nn::Batch batch = buf.range(test, 0, static_cast<int>(test.count));
  std::vector<std::int64_t> samples(static_cast<std::size_t>(test.count));
  std::iota(samples.begin(), samples.end(), 0);
  std::vector<std::vector<float>> pred(conds.size(), std::vector<float>(samples.size() * kPx));
  std::vector<float*> outs;
  for (auto& p : pred) outs.push_back(p.data());
  ConditionPredictor predictor(conds, positions, threshold);
  std::vector<bool> wanted;
  for (const Condition& c : conds) wanted.push_back(c.attenuated);
  predictor.predict(model, batch, samples, wanted, outs);
  return pred;
}

bool same_frame(const std::vector<float>& a, const std::vector<float>& b, std::size_t i) {
  return std::memcmp(a.data() + i * kPx, b.data() + i * kPx, kPx * sizeof(float)) == 0;
}

TEST(Schedule, SequencesAreRunsOfOneEpisode) {
  const std::vector<std::int32_t> episode{3, 3, 3, 3, 3, 4, 5, 5};
  const std::vector<double> want{0, 0.25, 0.5, 0.75, 1, 0, 0, 1};
  EXPECT_EQ(sequence_positions(episode), want);
  EXPECT_TRUE(sequence_positions({}).empty());
}

TEST(Schedule, RampWeightsAreTheSetsAtTheEnds) {
  const Condition r = parse_condition("ramp_WS0_WS5", "x");
  ASSERT_TRUE(r.schedule.has_value());
  EXPECT_FALSE(r.weights.has_value());
  EXPECT_FALSE(r.learned());
  EXPECT_EQ(r.schedule->kind, ScheduleKind::Ramp);
  EXPECT_EQ(ramp_weights(*r.schedule, 0.0), weight_sets()[0]);
  EXPECT_EQ(ramp_weights(*r.schedule, 1.0), weight_sets()[5]);
  const std::array<float, 3> mid = ramp_weights(*r.schedule, 0.5);
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_FLOAT_EQ(mid[k], (weight_sets()[0][k] + weight_sets()[5][k]) / 2);
}

TEST(Schedule, RampOverTheTestSequenceEndsAtTheFixedSets) {
  const DetectionImages d = load_detection_images(ds1().file);
  const train::SampleSet test = scaled_test();
  const EpochDetector det(d, conditions({"raw", "WS0", "WS5", "ramp_WS0_WS5"}));
  // The test part is the last 20 frames of one episode: one sequence.
  const std::vector<double>& pos = det.positions();
  ASSERT_EQ(pos.size(), 20u);
  EXPECT_EQ(pos.front(), 0.0);
  EXPECT_EQ(pos.back(), 1.0);
  nn::Model model(nn::ModelOptions::paper(), 7);  // a fresh output is alive on some cells
  const std::size_t last = pos.size() - 1;
  const auto pred = predict_all(model, test, det.conditions(), pos, det.threshold());
  EXPECT_TRUE(same_frame(pred[3], pred[1], 0));
  EXPECT_TRUE(same_frame(pred[3], pred[2], last));
  EXPECT_FALSE(same_frame(pred[3], pred[1], last / 2));
  EXPECT_FALSE(same_frame(pred[3], pred[2], last / 2));
  // The detection and the masks see the same predictions.
  for (DetectionPath path : {DetectionPath::WholeImage, DetectionPath::BoardCrops}) {
    const EpochDetector on(d, det.conditions(), det.threshold(), path);
    const EpochDetection got = on.measure(model, test);
    EXPECT_EQ(got.counts[3][0], got.counts[1][0]);
    EXPECT_EQ(got.counts[3][last], got.counts[2][last]);
  }
  for (double a : {0.0, 1.0}) {
    const std::vector<double> at(pos.size(), a);
    const auto m = condition_masks(model, test, det.conditions(), det.threshold(), at);
    const auto& fixed = m[a == 0.0 ? 1 : 2];
    EXPECT_EQ(m[3]->main_masked, fixed->main_masked) << a;
    EXPECT_EQ(m[3]->val_main, fixed->val_main) << a;
  }
  // A ramp without its samples' places is refused, not guessed.
  EXPECT_THROW(predict_all(model, test, det.conditions(), {}, det.threshold()),
               std::invalid_argument);
}

TEST(Schedule, SwitchRuleCountsCellsAboveTheThreshold) {
  std::vector<float> p(kPx, 0.0f);
  std::fill_n(p.begin(), 200, 0.001f);  // at the threshold: not masked
  std::fill_n(p.begin(), 102, 0.5f);    // 102 of 1024 cells masked: 0.0996
  EXPECT_FALSE(switch_takes_second(p.data(), 0.001f, 0.1f));
  p[102] = 0.0011f;  // 103: 0.1006
  EXPECT_TRUE(switch_takes_second(p.data(), 0.001f, 0.1f));
  EXPECT_FALSE(switch_takes_second(p.data(), 0.6f, 0.0f));  // nothing above: never the second
  EXPECT_TRUE(switch_takes_second(p.data(), 0.001f, 0.0f));
}

TEST(Schedule, SwitchTakesEachFramesSetByItsMiwPrediction) {
  const train::SampleSet test = scaled_test();
  nn::Model model(nn::ModelOptions::paper(), 7);
  const float threshold = nn::kReferenceMaskThreshold;
  std::vector<Condition> conds = conditions({"MIW", "WS2", "WS4", "switch_WS2_WS4"});
  // The share between the frames' MIW mask shares, so that both sets are taken.
  const auto first = predict_all(model, test, conds, {}, threshold);
  std::vector<double> shares;
  for (std::size_t i = 0; i < static_cast<std::size_t>(test.count); ++i)
    shares.push_back(static_cast<double>(std::count_if(
                         first[0].begin() + static_cast<std::ptrdiff_t>(i * kPx),
                         first[0].begin() + static_cast<std::ptrdiff_t>((i + 1) * kPx),
                         [&](float v) { return v > threshold; })) /
                     kPx);
  std::vector<double> sorted = shares;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_LT(sorted.front(), sorted.back()) << "the frames' MIW masks must differ";
  conds[3].schedule->switch_share =
      static_cast<float>((sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]) / 2);
  const int saved = omp_get_max_threads();
  std::vector<std::vector<float>> by_threads[2];
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    by_threads[threads - 1] = predict_all(model, test, conds, {}, threshold);
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(by_threads[0], by_threads[1]);
  const auto& pred = by_threads[0];
  int seconds = 0;
  for (std::size_t i = 0; i < shares.size(); ++i) {
    const bool second = shares[i] > conds[3].schedule->switch_share;
    seconds += second;
    EXPECT_TRUE(same_frame(pred[3], pred[second ? 2 : 1], i)) << "frame " << i;
  }
  EXPECT_GT(seconds, 0);
  EXPECT_LT(seconds, static_cast<int>(shares.size()));
  // Without MIW among the wanted conditions the rule still reads MIW's prediction.
  std::vector<Condition> alone = {conds[1], conds[2], conds[3]};
  EXPECT_EQ(predict_all(model, test, alone, {}, threshold)[2], pred[3]);
}

TEST(Schedule, NamesAreTheMetricsOnes) {
  const Condition s = parse_condition("switch_WS2_WS4", "x");
  ASSERT_TRUE(s.schedule.has_value());
  EXPECT_EQ(s.schedule->kind, ScheduleKind::Switch);
  EXPECT_EQ(s.schedule->first, weight_sets()[2]);
  EXPECT_EQ(s.schedule->second, weight_sets()[4]);
  EXPECT_FLOAT_EQ(s.schedule->switch_share, kSwitchShare);
  EXPECT_TRUE(metrics::known_condition("ramp_WS0_WS5"));
  EXPECT_EQ(metrics::schedule_name({metrics::kSwitch, 2, 4}), "switch_WS2_WS4");
  for (const char* bad : {"ramp_WS0_WS0", "ramp_WS0_WS6", "ramp_WS0", "ramp_WS0_WS5x", "switch"}) {
    EXPECT_FALSE(metrics::known_condition(bad)) << bad;
    try {
      parse_condition(bad, "job.toml:3");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("job.toml:3: condition '" + std::string(bad) + "' is not a schedule"),
                std::string::npos)
          << m;
      EXPECT_NE(m.find("_WSa_WSb, with a and b two different sets of WS0..WS5"), std::string::npos)
          << m;
    }
  }
}

}  // namespace
}  // namespace efference::attenuate
