// The flow-eval accumulators on hand-made fields (the figures are computed by hand below),
// and evaluate() on a small generated file with true motion.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/scratch.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "floweval/flow_eval.hpp"
#include "generate/pipeline.hpp"

namespace efference::floweval {
namespace {

namespace fs = std::filesystem;

struct Cells {
  std::vector<float> uv = std::vector<float>(2 * kCells, 0.0f);
  std::vector<std::uint8_t> valid = std::vector<std::uint8_t>(kCells, 1);
  std::vector<std::uint8_t> source = std::vector<std::uint8_t>(kCells, 0);
  Truth truth() const { return {uv.data(), valid.data(), source.data()}; }
};

constexpr float kScale = 52.0f, kThr = 0.001f;  // moving: magnitude > 0.052 px

TEST(FlowEvalAccumulate, EpeMagnitudeErrorAndIouPerSource) {
  Cells t;
  std::vector<float> u(kCells, 0.0f), v(kCells, 0.0f), target(kCells, 0.0f);
  auto set_est = [&](int c, float eu, float ev) {
    u[c] = eu;
    v[c] = ev;
    target[c] = std::sqrt(eu * eu + ev * ev) / kScale;
  };
  // Arm cells 0..3: truth (1, 0). Estimates: exact; (0, 1) (EPE sqrt 2, magnitude error 0);
  // (2, 0) (EPE 1, magnitude error 1); zero (EPE 1, error 1, not moving).
  for (int c = 0; c < 4; ++c) {
    t.source[c] = 1;
    t.uv[2 * c] = 1.0f;
  }
  set_est(0, 1, 0);
  set_est(1, 0, 1);
  set_est(2, 2, 0);
  // Ball cell 10: truth (0, -3), estimate (0, -2.5); ball cell 11 invalid: ignored though
  // its estimate is far off.
  t.source[10] = t.source[11] = 2;
  t.uv[21] = -3.0f;
  set_est(10, 0, -2.5f);
  t.valid[11] = 0;
  set_est(11, 9, 9);
  // Static cell 20 shows a spurious 0.1 px (moving), cell 21 0.05 px (below the threshold).
  set_est(20, 0.1f, 0);
  set_est(21, 0, 0.05f);

  EstimatorStats s;
  accumulate(t.truth(), {target.data(), u.data(), v.data()}, kScale, kThr, s);
  const GroupStats& arm = s.groups[1];
  EXPECT_EQ(arm.cells, 4);
  EXPECT_NEAR(arm.epe(), (0 + std::sqrt(2.0) + 1 + 1) / 4, 1e-6);
  EXPECT_NEAR(arm.magnitude_error(), (0 + 0 + 1 + 1) / 4.0, 1e-6);
  EXPECT_EQ(arm.true_moving, 4);
  EXPECT_EQ(arm.est_moving, 3);
  EXPECT_NEAR(*arm.iou(), 3.0 / 4, 1e-12);
  const GroupStats& ball = s.groups[2];
  EXPECT_EQ(ball.cells, 1);
  EXPECT_NEAR(ball.epe(), 0.5, 1e-6);
  EXPECT_NEAR(*ball.iou(), 1.0, 1e-12);
  const GroupStats& still = s.groups[0];
  EXPECT_EQ(still.cells, kCells - 4 - 2);
  EXPECT_EQ(still.est_moving, 1);
  EXPECT_EQ(still.true_moving, 0);
  EXPECT_NEAR(*still.iou(), 0.0, 1e-12);  // a spurious cell, no true one
  EXPECT_NEAR(still.magnitude_sum, 0.15, 1e-6);
  const GroupStats& all = s.groups[3];
  EXPECT_EQ(all.cells, kCells - 1);
  EXPECT_EQ(all.both_moving, 4);
  EXPECT_NEAR(*all.iou(), 4.0 / 6, 1e-12);  // union: 3 + 1 arm, 1 ball, 1 static
  // Without vectors there is no EPE, the rest is the same.
  EstimatorStats m;
  m.has_vectors = false;
  accumulate(t.truth(), {target.data(), nullptr, nullptr}, kScale, kThr, m);
  EXPECT_EQ(m.groups[1].epe_sum, 0.0);
  EXPECT_NEAR(m.groups[1].magnitude_error(), arm.magnitude_error(), 1e-12);
  // Nothing moving anywhere: no IoU.
  EXPECT_FALSE(GroupStats{}.iou().has_value());
}

TEST(FlowEvalAccumulate, StaticEdgesAndBorderProfile) {
  Cells t;
  std::vector<float> target(kCells, 0.0f);
  for (int y = 0; y < kSide; ++y) target[y * kSide + kSide - 1] = 0.2f / kScale;    // right column
  for (int x = 0; x < kSide; ++x) target[(kSide - 1) * kSide + x] = 0.4f / kScale;  // bottom row
  target[5 * kSide + 5] = 0.032f / kScale;                                          // interior
  EstimatorStats s;
  accumulate(t.truth(), {target.data(), nullptr, nullptr}, kScale, kThr, s);
  const StaticEdges& e = s.static_edges;
  EXPECT_EQ(e.cells[StaticEdges::kRight], kSide);
  EXPECT_EQ(e.cells[StaticEdges::kInterior], (kSide - 2) * (kSide - 2));
  EXPECT_NEAR(e.magnitude_sum[StaticEdges::kRight], 31 * 0.2 + 0.4, 1e-5);
  EXPECT_EQ(e.moving[StaticEdges::kBottom], kSide);
  EXPECT_EQ(e.moving[StaticEdges::kInterior], 0);

  BorderStats b;
  accumulate_border(target.data(), kScale, kThr, b);
  accumulate_border(std::vector<float>(kCells, 0.0f).data(), kScale, kThr, b);
  EXPECT_EQ(b.frames, 2);
  EXPECT_EQ(b.frames_nonzero, 1);
  EXPECT_NEAR(b.column_mean(kSide - 1), (31 * 0.2 + 0.4) / 64, 1e-6);
  EXPECT_NEAR(b.row_mean(kSide - 1), 0.4 / 2, 1e-6);
  EXPECT_NEAR(b.column_mean(0), 0.4 / 64, 1e-6);
  EXPECT_NEAR(b.interior_mean(), 0.032 / (2.0 * 30 * 30), 1e-9);
  EXPECT_NEAR(b.row_moving_fraction(kSide - 1), 0.5, 1e-12);
  EXPECT_NEAR(b.max, 0.4, 1e-6);
}

struct TempDir : efference::testing::TempDir {
  explicit TempDir(const std::string& tag) : efference::testing::TempDir("efference-fe", tag) {}
};

void generate_file(const fs::path& out, const std::vector<std::string>& overrides) {
  // A test-only file of a 400-sample collection: its 20 test samples, one episode.
  const std::string text =
      "[dataset]\nsamples = 400\nepisode_samples = 20\nseed = 5\nwarmup_s = 3.0\n"
      "test_only = true\n[world]\nscenario = \"DS3\"\n";
  generate::RunOptions o;
  o.threads = 2;
  o.quiet = true;
  generate::generate_dataset(
      generate::load_scenario(config::Config::parse(text, "fe.toml", overrides)), out, o);
}

TEST(FlowEval, EvaluatesAGeneratedFileAndReproducesItsTarget) {
  TempDir dir("eval");
  for (const char* method : {"farneback", "variational"}) {
    const fs::path f = dir.path / (std::string(method) + ".h5");
    generate_file(f, {"dataset.flow_true=true", std::string("flow.method=") + method});
    const Report r = evaluate(f);
    EXPECT_EQ(r.samples, 20);
    EXPECT_EQ(r.stored_method, method);
    // The file's settings reproduce the stored target; frame i+1 rebuilt from image_hi is
    // the next sample's frame i.
    EXPECT_EQ(r.stored_reproduced, 20) << method;
    EXPECT_EQ(r.next_frame_checked, 19);
    EXPECT_EQ(r.next_frame_mismatch, 0);
    EXPECT_GT(r.variational_solves, 0);
    EXPECT_LT(r.variational_max_residual, 1e-8);
    ASSERT_EQ(r.estimators.size(), 3u);
    EXPECT_EQ(r.estimators[0].name, std::string("stored:") + method);
    const int stored_as = std::string(method) == "farneback" ? 1 : 2;
    for (int g = 0; g < kGroups; ++g)
      EXPECT_EQ(r.estimators[0].groups[g].mag_err_sum,
                r.estimators[stored_as].groups[g].mag_err_sum)
          << method << " " << group_name(g);
    // Something moved (the arm), and the variational flow is exactly 0 on identical frames.
    EXPECT_GT(r.estimators[1].groups[1].cells, 0);
    EXPECT_GT(r.estimators[1].groups[3].true_moving, 0);
    EXPECT_EQ(r.variational_border.frames, 20);
    EXPECT_EQ(r.variational_border.frames_nonzero, 0);
    EXPECT_EQ(r.farneback_border.frames, 20);
    const nlohmann::ordered_json j = to_json(r);
    EXPECT_EQ(j.at("samples"), 20);
    EXPECT_TRUE(j.at("estimators").at(0).at("groups").at("arm").at("epe").is_null());
    EXPECT_FALSE(j.at("estimators").at(1).at("groups").at("arm").at("epe").is_null());
    EXPECT_EQ(j.at("identical_frames").at("farneback").at("column_mean").size(), 32u);
    EXPECT_NE(to_text(r).find("variational"), std::string::npos);
  }
  // The first N of the test part only.
  Options o;
  o.max_samples = 5;
  EXPECT_EQ(evaluate(dir.path / "farneback.h5", o).samples, 5);
}

TEST(FlowEval, AFileWithoutTrueMotionIsAnInputErrorNamingIt) {
  TempDir dir("nft");
  const fs::path f = dir.path / "plain.h5";
  generate_file(f, {});
  try {
    evaluate(f);
    FAIL() << "accepted a file without flow_true";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(f.string()), std::string::npos) << m;
    EXPECT_NE(m.find("/samples/flow_true"), std::string::npos) << m;
    EXPECT_NE(m.find("dataset.flow_true=true"), std::string::npos) << m;
  }
  EXPECT_THROW(evaluate(dir.path / "missing.h5"), InputError);
}

}  // namespace
}  // namespace efference::floweval
