// [flow] method and direction: the training target from either estimator, the optional
// direction channel (schema version 4), and the default's bytes left as they were.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "common/scratch.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "data/dataset.hpp"
#include "flow/variational_flow.hpp"
#include "generate/pipeline.hpp"
#include "render/renderer.hpp"
#include "vision/farneback.hpp"

namespace efference::generate {
namespace {

namespace fs = std::filesystem;

struct TempDir : efference::testing::TempDir {
  explicit TempDir(const std::string& tag) : efference::testing::TempDir("efference-fm", tag) {}
};
using efference::testing::slurp;

Scenario job_with(std::vector<std::string> overrides) {
  const std::string text =
      "[dataset]\nsamples = 40\nepisode_samples = 20\nseed = 5\nwarmup_s = 3.0\n[world]\n"
      "scenario = \"DS3\"\n";
  return load_scenario(config::Config::parse(text, "fm.toml", overrides));
}

void run(const Scenario& job, const fs::path& out, int threads) {
  RunOptions o;
  o.threads = threads;
  o.quiet = true;
  generate_dataset(job, out, o);
}

constexpr std::size_t kPx = data::kImage * data::kImage;

TEST(FlowMethod, KeysDefaultsAndErrors) {
  const Scenario d = job_with({});
  EXPECT_EQ(d.flow_method, FlowMethod::Farneback);
  EXPECT_FALSE(d.flow_direction);
  EXPECT_EQ(d.variational.alpha, flow::VariationalParams{}.alpha);
  const Scenario v = job_with(
      {"flow.method=variational", "flow.direction=true", "flow.alpha=0.05", "flow.warps=2"});
  EXPECT_EQ(v.flow_method, FlowMethod::Variational);
  EXPECT_STREQ(flow_method_name(v.flow_method), "variational");
  EXPECT_TRUE(v.flow_direction);
  EXPECT_EQ(v.variational.alpha, 0.05);
  EXPECT_EQ(v.variational.warps, 2);
  for (const char* bad :
       {"flow.method=horn", "flow.method=3", "flow.direction=1", "flow.alpha=0", "flow.warps=0"}) {
    try {
      job_with({bad});
      ADD_FAILURE() << "accepted " << bad;
    } catch (const ConfigError& e) {
      const std::string key = std::string(bad).substr(0, std::string(bad).find('='));
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

// The variational target: the same bytes for 1 and 2 threads; every field but the target is
// the Farneback file's; the target is the variational magnitude of the stored frames.
TEST(FlowMethod, VariationalTargetDeterministicAndOnlyTheTargetChanges) {
  TempDir dir("var");
  const Scenario var = job_with({"flow.method=variational"});
  run(var, dir.path / "v1.h5", 1);
  run(var, dir.path / "v2.h5", 2);
  const std::string a = slurp(dir.path / "v1.h5");
  ASSERT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == slurp(dir.path / "v2.h5")) << "1 vs 2 threads differ";
  run(job_with({}), dir.path / "f.h5", 2);

  const data::Samples v = data::read_samples(dir.path / "v1.h5", 0, -1, true);
  const data::Samples f = data::read_samples(dir.path / "f.h5", 0, -1, true);
  EXPECT_FALSE(data::read_info(dir.path / "v1.h5").flow_direction);
  ASSERT_EQ(v.count, 40);
  EXPECT_EQ(v.image, f.image);
  EXPECT_EQ(v.image_hi, f.image_hi);
  EXPECT_EQ(v.joints, f.joints);
  EXPECT_EQ(v.source, f.source);
  EXPECT_NE(v.flow, f.flow);

  flow::VariationalFlow vf(var.variational);
  render::Frame hi;
  hi.width = v.hi_width;
  hi.height = v.hi_height;
  std::vector<std::uint8_t> next;
  int moving = 0;
  for (std::int64_t i = 0; i < v.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const std::size_t hpx = static_cast<std::size_t>(hi.width) * hi.height;
    hi.gray.assign(v.image_hi.begin() + static_cast<long>(k * hpx),
                   v.image_hi.begin() + static_cast<long>((k + 1) * hpx));
    render::area_downsample(hi, data::kImage, data::kImage, next);
    const std::vector<float> want = flow::magnitude(
        vf.estimate(&v.image[k * kPx], next.data(), data::kImage, data::kImage), var.flow_scale);
    ASSERT_EQ(std::memcmp(want.data(), &v.flow[k * kPx], kPx * sizeof(float)), 0) << "sample " << i;
    for (std::size_t c = 0; c < kPx; ++c) moving += v.flow[k * kPx + c] > 0.001f;
  }
  EXPECT_GT(moving, 100) << "nothing moved: the comparison above proves little";
}

// flow.direction adds /samples/flow_direction (schema version 4) and leaves the rest of
// the file as it was: with Farneback, /samples/flow is the default path's, bit for bit.
TEST(FlowMethod, DirectionIsAnOptionalChannelBesideAnUnchangedTarget) {
  TempDir dir("dir");
  run(job_with({}), dir.path / "plain.h5", 2);
  run(job_with({"flow.direction=true"}), dir.path / "dir.h5", 2);
  const data::DatasetInfo pi = data::read_info(dir.path / "plain.h5");
  const data::DatasetInfo di = data::read_info(dir.path / "dir.h5");
  EXPECT_EQ(pi.schema_version, data::kSchemaVersion);
  EXPECT_FALSE(pi.flow_direction);
  EXPECT_TRUE(di.flow_direction);
  const data::Samples p = data::read_samples(dir.path / "plain.h5");
  const data::Samples d = data::read_samples(dir.path / "dir.h5");
  EXPECT_TRUE(p.flow_direction.empty());
  ASSERT_EQ(d.flow_direction.size(), static_cast<std::size_t>(d.count) * kPx);
  EXPECT_EQ(std::memcmp(p.flow.data(), d.flow.data(), p.flow.size() * sizeof(float)), 0);
  // Where there is motion the angle is atan2's; where none, 0. A magnitude 0 cell has no
  // direction, and at least some cells move in every direction quadrant over the file.
  int quadrants[4] = {0, 0, 0, 0}, zero_mag_nonzero_dir = 0;
  for (std::size_t c = 0; c < d.flow.size(); ++c) {
    const float a = d.flow_direction[c];
    ASSERT_LE(std::abs(a), std::numbers::pi_v<float>) << c;
    if (d.flow[c] == 0.0f) zero_mag_nonzero_dir += a != 0.0f;
    if (d.flow[c] * 52.0f > 0.1f)
      ++quadrants[static_cast<int>((a + std::numbers::pi) / (std::numbers::pi / 2)) % 4];
  }
  EXPECT_EQ(zero_mag_nonzero_dir, 0);
  for (int q = 0; q < 4; ++q) EXPECT_GT(quadrants[q], 0) << "quadrant " << q;
  // And it is the angle of the flow the target came from: Farneback recomputed on the
  // stored frames of every sample.
  const data::Samples dh = data::read_samples(dir.path / "dir.h5", 0, -1, true);
  render::Frame hi;
  hi.width = dh.hi_width;
  hi.height = dh.hi_height;
  std::vector<std::uint8_t> next;
  flow::FlowField ff;
  ff.width = ff.height = data::kImage;
  ff.u.resize(kPx);
  ff.v.resize(kPx);
  for (std::int64_t i = 0; i < dh.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const std::size_t hpx = static_cast<std::size_t>(hi.width) * hi.height;
    hi.gray.assign(dh.image_hi.begin() + static_cast<long>(k * hpx),
                   dh.image_hi.begin() + static_cast<long>((k + 1) * hpx));
    render::area_downsample(hi, data::kImage, data::kImage, next);
    vision::farneback_flow(&dh.image[k * kPx], next.data(), data::kImage, data::kImage,
                           vision::FarnebackParams{}, ff.u.data(), ff.v.data());
    const std::vector<float> want = flow::direction(ff);
    for (std::size_t c = 0; c < kPx; ++c) {
      if (dh.flow[k * kPx + c] == 0.0f) continue;
      ASSERT_EQ(want[c], dh.flow_direction[k * kPx + c]) << "sample " << i << " cell " << c;
    }
  }
  const std::string script = std::string(EFFERENCE_SOURCE_DIR) + "/tests/data/check_schema.py";
  const std::string cmd = "/usr/bin/python3 " + script + " " + (dir.path / "dir.h5").string() +
                          " --samples 40 --flow-direction";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

}  // namespace
}  // namespace efference::generate
