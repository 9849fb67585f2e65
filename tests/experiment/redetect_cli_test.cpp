// `efference detect` on a finished small job: with the job's own [detect] settings it gives
// the run's own rows of the last epoch, byte for byte; a new threshold changes the masks'
// rows; a key outside [detect], and a folder that is no finished job, are refused.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "common/run_cli.hpp"
#include "common/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using efference::testing::run_cli;
using efference::testing::slurp;

// The rows of `csv` whose epoch is `epoch` and whose metric is a detection row (markers or
// an attenuated condition's mask measure, condition not "-").
std::string detection_rows(const std::string& csv, int epoch) {
  std::istringstream in(csv);
  std::string line, out;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() == 7 && f[3] == std::to_string(epoch) && f[4] != "-") out += line + "\n";
  }
  return out;
}

TEST(Redetect, RecountsTheLastEpochFromTheCheckpoints) {
  efference::testing::TempDir dir("efference-redetect", "job");
  const fs::path job = dir.path / "job.toml", out = dir.path / "run";
  std::ofstream(job) << "[run]\nreps = 2\n\n[[dataset]]\nname = \"ds1\"\nscenario = \""
                     << EFFERENCE_SOURCE_DIR
                     << "/datasets/ds1.toml\"\nsamples = 400\nset = "
                        "[\"dataset.episode_samples=100\"]\n\n[train]\nexperiment = 1\n"
                        "phases = [\"ds1\"]\ntest = \"ds1\"\nepochs = 2\nvariant = \"as-coded\"\n"
                        "output = \"leaky\"\noutput_init = 0.1\n\n[detect]\n";
  ASSERT_EQ(run_cli("run " + job.string() + " --data " + (dir.path / "data").string() + " --out " +
                        out.string() + " --quiet",
                    dir.path)
                .code,
            0);
  const fs::path same = dir.path / "same";
  const auto r = run_cli("detect " + out.string() + " --out " + same.string(), dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string expected = detection_rows(slurp(out / "metrics.csv"), 1);
  ASSERT_FALSE(expected.empty());
  // The model is alive (the jobs' leaky output), so the masks and the threshold matter.
  ASSERT_EQ(expected.find(",MIW,main_masked,0\n"), std::string::npos) << expected;
  EXPECT_EQ(detection_rows(slurp(same / "metrics.csv"), 1), expected);
  EXPECT_NE(slurp(same / "job.toml").find("# detect: recounted from the checkpoints of "),
            std::string::npos);

  const fs::path high = dir.path / "high";
  ASSERT_EQ(run_cli("detect " + out.string() + " --out " + high.string() +
                        " --set detect.threshold=0.05 --threads 2",
                    dir.path)
                .code,
            0);
  EXPECT_NE(detection_rows(slurp(high / "metrics.csv"), 1), expected);
  EXPECT_NE(slurp(high / "job.toml").find("threshold = 0.05"), std::string::npos);

  const auto train_key = run_cli(
      "detect " + out.string() + " --out " + (dir.path / "x").string() + " --set train.epochs=3",
      dir.path);
  EXPECT_EQ(train_key.code, 2);
  EXPECT_NE(train_key.err.find("--set train.epochs=3"), std::string::npos) << train_key.err;
  const auto not_a_job = run_cli(
      "detect " + (dir.path / "data").string() + " --out " + (dir.path / "y").string(), dir.path);
  EXPECT_NE(not_a_job.code, 0);
  EXPECT_NE(not_a_job.err.find("job.toml"), std::string::npos) << not_a_job.err;
  EXPECT_FALSE(fs::exists(dir.path / "x"));
  EXPECT_FALSE(fs::exists(dir.path / "y"));
}

}  // namespace
