// The main output's error split by what moved (/samples/source): evaluate sums it over the
// arm's and the balls' pixels exactly as the prediction gives it; the epoch's err_self,
// err_other and arm_iou are those sums per pixel, with no row for a set without such pixels;
// the loader keeps the test part's source map (the reader refuses values other than 0..2),
// and the rows are the same bytes for 1 and 2 threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "dataset_file.hpp"
#include "fake_model.hpp"
#include "run_helpers.hpp"
#include "train/loader.hpp"
#include "train/trainer.hpp"

namespace efference::train {
namespace {

// Arm on the left third of every image, balls on a band at the bottom of odd samples.
SampleSet with_source(SampleSet s, bool balls) {
  s.source.assign(static_cast<std::size_t>(s.count) * kPixels, 0);
  for (std::int64_t i = 0; i < s.count; ++i)
    for (int p = 0; p < kPixels; ++p) {
      const int x = p % 32, y = p / 32;
      std::uint8_t v = x < 11 ? 1 : 0;
      if (balls && i % 2 == 1 && y >= 28) v = 2;
      s.source[static_cast<std::size_t>(i * kPixels + p)] = v;
    }
  return s;
}

TEST(SelfOther, EvaluateSplitsTheErrorBySource) {
  SampleSet test = with_source(testing::learnable_set(20, 2), true);
  scale_inputs(test, Scaling::Limits);
  nn::Model model(nn::ModelOptions::paper(), 7);  // a fresh output is alive on most pixels
  BatchBuffer buf(20);
  const nn::Batch batch = buf.range(test, 0, 20);
  ASSERT_NE(batch.source, nullptr);
  const nn::LossTerms t = model.evaluate(batch, nn::kReferenceMaskThreshold);
  std::vector<float> pred(20 * kPixels);
  model.predict(batch, pred.data(), nullptr);
  double self = 0, other = 0, rest = 0;
  std::int64_t self_px = 0, other_px = 0, self_masked = 0;
  for (std::size_t k = 0; k < pred.size(); ++k) {
    const double r = static_cast<double>(pred[k]) - test.flow[k];
    if (test.source[k] == 1) {
      self += r * r, ++self_px;
      self_masked += pred[k] > nn::kReferenceMaskThreshold;
    } else if (test.source[k] == 2) {
      other += r * r, ++other_px;
    } else {
      rest += r * r;
    }
  }
  EXPECT_EQ(t.self_pixels, self_px);
  EXPECT_EQ(t.other_pixels, other_px);
  EXPECT_EQ(t.self_masked, self_masked);
  EXPECT_GT(self_masked, 0);
  EXPECT_NEAR(t.self_se, self, 1e-9 * self);
  EXPECT_NEAR(t.other_se, other, 1e-9 * other);
  EXPECT_NEAR(t.self_se + t.other_se + rest, t.main_se, 1e-5 * t.main_se);  // main_se in float
  // Without a source map nothing is split.
  SampleSet plain = test;
  plain.source.clear();
  const nn::LossTerms u = model.evaluate(buf.range(plain, 0, 20), nn::kReferenceMaskThreshold);
  EXPECT_EQ(u.self_pixels + u.other_pixels, 0);
  EXPECT_EQ(u.main_se, t.main_se);
}

TEST(SelfOther, RowsOnlyWhereTheSetHasThePixels) {
  EpochMetrics m;
  EXPECT_EQ(epoch_rows(1, 0, 0, 0, m).size(), 12u);  // no source map: the rows of before
  m.err_self = 0.25;
  m.arm_iou = 0.5;
  const auto rows = epoch_rows(1, 0, 0, 0, m);
  ASSERT_EQ(rows.size(), 14u);
  EXPECT_EQ(rows[12].metric, "err_self");
  EXPECT_EQ(rows[12].value, 0.25);
  EXPECT_EQ(rows[13].metric, "arm_iou");
  for (const auto& r : rows) EXPECT_NE(r.metric, "err_other");
  // metrics.csv reads them back.
  const auto back = metrics::parse_csv(metrics::format_csv(rows), "t");
  EXPECT_EQ(back.size(), rows.size());
}

struct ThreadScope {
  explicit ThreadScope(int n) : saved(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadScope() { omp_set_num_threads(saved); }
  int saved;
};

TEST(SelfOther, EpochMetricsFromTheTestSetsSourceSameForOneAndTwoThreads) {
  const auto dir = testing::temp_dir("efference_self_other", "run");
  testing::write_dataset(dir / "train.h5", testing::learnable_set(60, 1));
  testing::write_dataset(dir / "test.h5", with_source(testing::learnable_set(400, 2), true));
  testing::write_dataset(dir / "arm.h5", with_source(testing::learnable_set(400, 3), false));
  RunSpec spec;
  spec.seed = 5;
  spec.model = nn::ModelOptions::paper();
  spec.epochs = 2;
  spec.quiet = true;
  spec.config_hash = "test";
  for (const char* name : {"test.h5", "arm.h5"}) {
    SCOPED_TRACE(name);
    const TrainData data = TrainData::load({{dir / "train.h5"}}, dir / name, Scaling::Limits);
    ASSERT_TRUE(data.test().has_source());
    std::vector<MetricRow> by_threads[2];
    for (int threads : {1, 2}) {
      ThreadScope t(threads);
      by_threads[threads - 1] = train_run(spec, data).loop.metrics;
    }
    EXPECT_EQ(metrics::format_csv(by_threads[0]), metrics::format_csv(by_threads[1]));
    const auto& rows = by_threads[0];
    const bool balls = std::string(name) == "test.h5";
    int self = 0, other = 0, iou = 0;
    for (const auto& r : rows) {
      self += r.metric == "err_self";
      other += r.metric == "err_other";
      iou += r.metric == "arm_iou";
      if (r.metric == "err_self" || r.metric == "err_other") {
        EXPECT_GE(r.value, 0);
      }
      if (r.metric == "arm_iou") {
        EXPECT_TRUE(r.value >= 0 && r.value <= 1) << r.value;
      }
    }
    EXPECT_EQ(self, 2);
    EXPECT_EQ(iou, 2);
    EXPECT_EQ(other, balls ? 2 : 0);  // an arm-only set (DS1) has no err_other row
  }
  std::filesystem::remove_all(dir);
}

TEST(SelfOther, TheLoaderKeepsTheTestPartsSourceAndTheReadersChecks) {
  const auto dir = testing::temp_dir("efference_self_other", "bad");
  SampleSet s = with_source(testing::learnable_set(40, 1), false);
  testing::write_dataset(dir / "good.h5", s);
  const SampleSet test = load_part(dir / "good.h5", Part::Test, true);
  ASSERT_TRUE(test.has_source());
  EXPECT_TRUE(std::equal(test.source.begin(), test.source.end(),
                         s.source.end() - static_cast<std::ptrdiff_t>(test.source.size())));
  EXPECT_FALSE(load_part(dir / "good.h5", Part::Train).has_source());  // training needs none
  s.source[39 * kPixels + 3] = 7;  // in the test part (the last 5%)
  testing::write_dataset(dir / "bad.h5", s);
  try {
    load_part(dir / "bad.h5", Part::Test, true);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.h5: /samples/source"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace efference::train
