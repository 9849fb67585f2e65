// End-to-end generation of small datasets (60 samples in episodes of 20).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>

#include "common/scratch.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/split.hpp"
#include "generate/pipeline.hpp"
#include "render/renderer.hpp"

namespace efference::generate {
namespace {

namespace fs = std::filesystem;

struct TempDir : efference::testing::TempDir {
  explicit TempDir(const std::string& tag) : efference::testing::TempDir("efference-gen", tag) {}
};
using efference::testing::slurp;

Scenario small_job(const std::string& scenario, std::vector<std::string> overrides = {},
                   std::int64_t samples = 60) {
  const std::string text = "[dataset]\nsamples = " + std::to_string(samples) +
                           "\nepisode_samples = 20\nseed = 5\n[world]\nscenario = \"" + scenario +
                           "\"\n";
  return load_scenario(config::Config::parse(text, "small-" + scenario + ".toml", overrides));
}

RunResult run(const Scenario& job, const fs::path& out, int threads, int capacity = 0) {
  RunOptions o;
  o.threads = threads;
  o.quiet = true;
  o.reorder_capacity = capacity;
  return generate_dataset(job, out, o);
}

TEST(Pipeline, ByteIdenticalForOneAndTwoThreadsAndAcrossRuns) {
  TempDir dir("det");
  const Scenario job = small_job("DS3", {"dataset.warmup_s=3.0"});
  run(job, dir.path / "t1.h5", 1);
  run(job, dir.path / "t2.h5", 2);
  run(job, dir.path / "t2c1.h5", 2, 1);  // reorder buffer of one episode
  const std::string a = slurp(dir.path / "t1.h5");
  ASSERT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == slurp(dir.path / "t2.h5")) << "1 vs 2 threads differ";
  EXPECT_TRUE(a == slurp(dir.path / "t2c1.h5")) << "reorder capacity changed the bytes";
  run(job, dir.path / "again.h5", 2);
  EXPECT_TRUE(a == slurp(dir.path / "again.h5")) << "two runs differ";
  // Only the datasets are in the directory: no temporaries left.
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path)) ++n;
  EXPECT_EQ(n, 4);
}

TEST(Pipeline, SchemaReadBackByReaderAndH5py) {
  TempDir dir("schema");
  const Scenario job = small_job("DS2");
  const RunResult r = run(job, dir.path / "d.h5", 2);
  EXPECT_EQ(r.samples, 60);
  const data::DatasetInfo info = data::read_info(dir.path / "d.h5");
  EXPECT_EQ(info.scenario, "DS2");
  EXPECT_EQ(info.seed, 5u);
  EXPECT_EQ(info.samples, 60);
  EXPECT_EQ(info.episode_samples, 20);
  EXPECT_EQ(info.config, job.canonical);
  EXPECT_EQ(info.config_hash, job.hash);
  EXPECT_NE(info.library_versions.find("hdf5"), std::string::npos) << info.library_versions;
  EXPECT_NE(info.library_versions.find("opencv"), std::string::npos) << info.library_versions;
  EXPECT_EQ(info.hi_width, job.world.image_width);
  EXPECT_EQ(info.hi_height, job.world.image_height);
  const data::Samples s = data::read_samples(dir.path / "d.h5", 0, -1, true);
  ASSERT_EQ(s.count, 60);
  // Episodes of 20 and the 5 Hz clock restarting in each.
  EXPECT_EQ(s.episode[0], 0);
  EXPECT_EQ(s.episode[19], 0);
  EXPECT_EQ(s.episode[20], 1);
  EXPECT_EQ(s.episode[59], 2);
  EXPECT_NEAR(s.time[1] - s.time[0], 0.2, 1e-9);
  EXPECT_NEAR(s.time[20], s.time[0], 1e-9);
  // Pairing: image_hi[i] is frame i+1, so within an episode its 32x32 downsample is
  // exactly image[i+1] (an off-by-one in the pairing fails here).
  const std::size_t hpx = static_cast<std::size_t>(s.hi_width) * s.hi_height;
  int differing = 0;
  for (std::size_t i = 0; i + 1 < 60; ++i) {
    if (s.episode[i] != s.episode[i + 1]) continue;
    render::Frame f;
    f.width = s.hi_width;
    f.height = s.hi_height;
    f.gray.assign(s.image_hi.begin() + static_cast<long>(i * hpx),
                  s.image_hi.begin() + static_cast<long>((i + 1) * hpx));
    std::vector<std::uint8_t> small;
    render::area_downsample(f, 32, 32, small);
    ASSERT_TRUE(
        std::equal(small.begin(), small.end(), s.image.begin() + static_cast<long>((i + 1) * 1024)))
        << "image_hi[" << i << "] is not frame i+1";
    differing +=
        !std::equal(small.begin(), small.end(), s.image.begin() + static_cast<long>(i * 1024));
  }
  EXPECT_GT(differing, 10) << "consecutive frames are identical: nothing moves";
  const data::Background bg = data::read_background(dir.path / "d.h5");
  EXPECT_EQ(bg.image_hi.size(), s.image_hi.size() / 60);
  const std::string script = std::string(EFFERENCE_SOURCE_DIR) + "/tests/data/check_schema.py";
  const std::string cmd = "/usr/bin/python3 " + script + " " + (dir.path / "d.h5").string() +
                          " --samples 60 --hi " + std::to_string(info.hi_width) + "x" +
                          std::to_string(info.hi_height);
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_EQ(std::system(("h5dump -H " + (dir.path / "d.h5").string() + " > /dev/null").c_str()), 0);
}

// Cells farther than `r` cells from any moving object.
std::vector<bool> far_from_motion(const std::uint8_t* src, int r) {
  std::vector<bool> far(32 * 32, true);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      if (src[y * 32 + x] != 0)
        for (int v = std::max(0, y - r); v <= std::min(31, y + r); ++v)
          for (int u = std::max(0, x - r); u <= std::min(31, x + r); ++u) far[v * 32 + u] = false;
  return far;
}

TEST(Pipeline, FlowHighWhereTheArmMovesNearZeroWhereNothingMoves) {
  TempDir dir("flow");
  run(small_job("DS1"), dir.path / "d.h5", 2);
  const data::Samples s = data::read_samples(dir.path / "d.h5");
  double arm = 0, still = 0;
  std::int64_t n_arm = 0, n_still = 0, n_ball = 0;
  for (std::int64_t i = 0; i < s.count; ++i) {
    const std::uint8_t* src = &s.source[static_cast<std::size_t>(i) * 1024];
    const float* flow = &s.flow[static_cast<std::size_t>(i) * 1024];
    const auto far = far_from_motion(src, 3);
    for (int p = 0; p < 1024; ++p) {
      if (src[p] == 1) {
        arm += flow[p];
        ++n_arm;
      }
      n_ball += src[p] == 2;
      if (far[p]) {
        still += flow[p];
        ++n_still;
      }
    }
  }
  ASSERT_GT(n_arm, 100) << "the arm never moved in view";
  ASSERT_GT(n_still, 1000);
  EXPECT_EQ(n_ball, 0);
  const double mean_arm = arm / n_arm, mean_still = still / n_still;
  std::printf("mean flow: moving arm %.5f, far from motion %.6f\n", mean_arm, mean_still);
  EXPECT_GT(mean_arm, 10 * mean_still);
  EXPECT_LT(mean_still, 0.05 / 52) << "more than 0.05 px of flow where nothing moves";
}

struct Stats {
  double mean_flow = 0;
  std::int64_t ball_cells = 0;
};
Stats stats_of(const fs::path& p) {
  const data::Samples s = data::read_samples(p);
  Stats st;
  for (float f : s.flow) st.mean_flow += f;
  st.mean_flow /= static_cast<double>(s.flow.size());
  for (std::uint8_t v : s.source) st.ball_cells += v == 2;
  return st;
}

TEST(Pipeline, BallsOnlyInDs2AndDs3AndDs3FlowExceedsDs1) {
  TempDir dir("scen");
  // The same seed gives the same babbling; only the balls differ. One thread: this test
  // is about content (threading is the determinism test's business).
  run(small_job("DS1", {"dataset.warmup_s=10.0"}), dir.path / "ds1.h5", 1);
  run(small_job("DS2", {"dataset.warmup_s=19.0"}, 100), dir.path / "ds2.h5", 1);
  run(small_job("DS3", {"dataset.warmup_s=10.0"}), dir.path / "ds3.h5", 1);
  const Stats s1 = stats_of(dir.path / "ds1.h5"), s2 = stats_of(dir.path / "ds2.h5"),
              s3 = stats_of(dir.path / "ds3.h5");
  std::printf("mean flow DS1 %.6f DS2 %.6f DS3 %.6f; ball cells %lld %lld %lld\n", s1.mean_flow,
              s2.mean_flow, s3.mean_flow, static_cast<long long>(s1.ball_cells),
              static_cast<long long>(s2.ball_cells), static_cast<long long>(s3.ball_cells));
  EXPECT_EQ(s1.ball_cells, 0);
  EXPECT_GT(s2.ball_cells, 0);
  EXPECT_GT(s3.ball_cells, s2.ball_cells);
  EXPECT_GT(s3.mean_flow, s1.mean_flow);
}

// A test-only file holds exactly the rows the whole collection has in its test part, and
// says which rows they are; the trainer reads all of it as test part and none as train part.
TEST(Pipeline, TestOnlyFileIsTheWholeCollectionsTestPart) {
  TempDir dir("tonly");
  // 110 samples in episodes of 20: 5% is 6 samples, so the cut (104) lies inside the last
  // episode (100..109), which must be simulated from its start.
  const Scenario whole = small_job("DS2", {"dataset.warmup_s=19.0"}, 110);
  const Scenario tail = small_job("DS2", {"dataset.warmup_s=19.0", "dataset.test_only=true"}, 110);
  EXPECT_NE(whole.hash, tail.hash);
  run(whole, dir.path / "whole.h5", 2);
  const RunResult r = run(tail, dir.path / "tail.h5", 2);
  const data::DatasetInfo w = data::read_info(dir.path / "whole.h5");
  const data::DatasetInfo t = data::read_info(dir.path / "tail.h5");
  const auto [begin, end] = data::part_range(w, data::Part::Test);
  ASSERT_EQ(begin, 104);
  EXPECT_EQ(r.samples, end - begin);
  EXPECT_TRUE(t.test_only);
  EXPECT_FALSE(w.test_only);
  EXPECT_EQ(t.first_sample, begin);
  EXPECT_EQ(t.collection_samples, 110);
  EXPECT_EQ(w.collection_samples, 110);
  EXPECT_EQ(t.samples, end - begin);
  EXPECT_EQ(data::part_range(t, data::Part::Test), (std::pair<std::int64_t, std::int64_t>{0, 6}));
  EXPECT_THROW(data::part_range(t, data::Part::Train), InputError);
  const data::Samples a = data::read_samples(dir.path / "whole.h5", begin, end - begin, true);
  const data::Samples b = data::read_samples(dir.path / "tail.h5", 0, t.samples, true);
  EXPECT_EQ(a.image, b.image);
  EXPECT_EQ(a.image_hi, b.image_hi);
  EXPECT_EQ(a.joints, b.joints);
  EXPECT_EQ(a.flow, b.flow);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.episode, b.episode);
}

// motion_seed gives two scenarios the same babbling: the commands (the babbling targets)
// are identical, while the balls' seed stays the scenario's own.
TEST(Pipeline, SharedMotionSeedGivesTheSameCommands) {
  TempDir dir("motion");
  run(small_job("DS1", {"dataset.warmup_s=19.0"}, 100), dir.path / "ds1.h5", 1);
  run(small_job("DS2", {"dataset.warmup_s=19.0", "dataset.seed=6", "dataset.motion_seed=5"}, 100),
      dir.path / "paired.h5", 1);
  run(small_job("DS2", {"dataset.warmup_s=19.0", "dataset.seed=6"}, 100), dir.path / "own.h5", 1);
  const data::Samples d1 = data::read_samples(dir.path / "ds1.h5", 0, 100, false);
  const data::Samples paired = data::read_samples(dir.path / "paired.h5", 0, 100, false);
  const data::Samples own = data::read_samples(dir.path / "own.h5", 0, 100, false);
  EXPECT_EQ(d1.commands, paired.commands);
  EXPECT_NE(d1.commands, own.commands);
  EXPECT_GT(stats_of(dir.path / "paired.h5").ball_cells, 0);
}

TEST(Pipeline, UnwritableOutputFailsBeforeAnyWork) {
  TempDir dir("unw");
  std::ofstream(dir.path / "plain") << "x";
  EXPECT_THROW(run(small_job("DS1"), dir.path / "plain" / "d.h5", 1), IoError);
  EXPECT_THROW(run(small_job("DS1"), dir.path / "missing" / "d.h5", 1), IoError);
  EXPECT_THROW(run(small_job("DS1"), dir.path, 1), IoError);  // a directory
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path)) ++n;
  EXPECT_EQ(n, 1);
}

}  // namespace
}  // namespace efference::generate
