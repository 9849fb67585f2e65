// /samples/flow_true (schema version 2): only with [dataset] flow_true, the same bytes for
// any thread count, and consistent with the other ground truth, the source mask.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/scratch.hpp"
#include "config/config.hpp"
#include "core/error.hpp"
#include "data/dataset.hpp"
#include "generate/pipeline.hpp"

namespace efference::generate {
namespace {

namespace fs = std::filesystem;

struct TempDir : efference::testing::TempDir {
  explicit TempDir(const std::string& tag) : efference::testing::TempDir("efference-ft", tag) {}
};
using efference::testing::slurp;

Scenario job_with(const std::string& scenario, std::vector<std::string> overrides) {
  const std::string text =
      "[dataset]\nsamples = 40\nepisode_samples = 20\nseed = 5\n[world]\nscenario = \"" + scenario +
      "\"\n";
  return load_scenario(config::Config::parse(text, "ft-" + scenario + ".toml", overrides));
}

void run(const Scenario& job, const fs::path& out, int threads) {
  RunOptions o;
  o.threads = threads;
  o.quiet = true;
  generate_dataset(job, out, o);
}

TEST(TrueMotionDataset, OffByDefaultAndABooleanKey) {
  EXPECT_FALSE(job_with("DS1", {}).dataset.flow_true);
  EXPECT_TRUE(job_with("DS1", {"dataset.flow_true=true"}).dataset.flow_true);
  EXPECT_THROW(job_with("DS1", {"dataset.flow_true=3"}), ConfigError);
}

TEST(TrueMotionDataset, SameBytesForOneAndTwoThreads) {
  TempDir dir("det");
  const Scenario job = job_with("DS3", {"dataset.flow_true=true", "dataset.warmup_s=3.0"});
  run(job, dir.path / "t1.h5", 1);
  run(job, dir.path / "t2.h5", 2);
  const std::string a = slurp(dir.path / "t1.h5");
  ASSERT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == slurp(dir.path / "t2.h5")) << "1 vs 2 threads differ";
  EXPECT_TRUE(data::read_info(dir.path / "t1.h5").flow_true);
  const std::string script = std::string(EFFERENCE_SOURCE_DIR) + "/tests/data/check_schema.py";
  const std::string cmd = "/usr/bin/python3 " + script + " " + (dir.path / "t1.h5").string() +
                          " --samples 40 --flow-true";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

// Where nothing changed between the frames (source 0) the motion is that of static
// surfaces, 0, and observable; where the arm moved there is motion.
TEST(TrueMotionDataset, ZeroWhereNothingMovesMotionWhereTheArmDoes) {
  TempDir dir("content");
  run(job_with("DS1", {"dataset.flow_true=true"}), dir.path / "d.h5", 2);
  const data::Samples s = data::read_samples(dir.path / "d.h5");
  std::int64_t still = 0, still_valid = 0, still_zero = 0, arm = 0, arm_valid = 0;
  double still_max = 0, arm_sum = 0;
  for (std::size_t c = 0; c < s.source.size(); ++c) {
    const double m = std::hypot(s.flow_true[2 * c], s.flow_true[2 * c + 1]);
    if (s.source[c] == 0) {
      ++still;
      still_valid += s.flow_true_valid[c];
      still_zero += m == 0.0;
      still_max = std::max(still_max, m);
    } else {
      ++arm;
      if (s.flow_true_valid[c]) {
        ++arm_valid;
        arm_sum += m;
      }
    }
  }
  std::printf(
      "source 0: %lld cells, %.4f valid, %.4f exactly 0, max %.4f; arm: %lld cells, %.4f "
      "valid, mean |motion| %.4f cells\n",
      static_cast<long long>(still), double(still_valid) / still, double(still_zero) / still,
      still_max, static_cast<long long>(arm), double(arm_valid) / arm,
      arm_valid ? arm_sum / arm_valid : 0.0);
  // Measured on this job: all source-0 cells valid, 99.2% of them exactly 0 (96.3% with the
  // scene layout of main at 514bfa7; the rest lie on arm links that moved less than a pixel,
  // so no id changed), at most 0.0018 cells; 35% (45%) of the arm cells valid, the others
  // mostly occluded or uncovered, with 0.54 (0.61) cells of motion.
  ASSERT_GT(still, 10000);
  ASSERT_GT(arm, 500) << "the arm never moved in view";
  EXPECT_GE(double(still_valid) / still, 0.999);
  EXPECT_GE(double(still_zero) / still, 0.9);
  // A motion of a detection pixel (0.1 cells) or more would have changed some pixel's id.
  EXPECT_LT(still_max, 0.1);
  EXPECT_GE(double(arm_valid) / arm, 0.2);
  EXPECT_GT(arm_sum / arm_valid, 0.1);
}

}  // namespace
}  // namespace efference::generate
