// A [sweep] job through the binary: its variants' names and kinds, a detection-only variant
// recounted from the trained one's kept weights into the bytes of training it again, --resume
// skipping finished variants, and the errors for a bad [sweep].
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "common/run_cli.hpp"
#include "common/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using efference::testing::run_cli;
using efference::testing::run_cli_output;
using efference::testing::slurp;

std::string small_job(const std::string& sweep) {
  return std::string("[run]\nreps = 2\n\n[[dataset]]\nname = \"ds1\"\nscenario = \"") +
         EFFERENCE_SOURCE_DIR +
         "/datasets/ds1.toml\"\nsamples = 400\nset = [\"dataset.episode_samples=100\"]\n\n"
         "[train]\nexperiment = 1\nphases = [\"ds1\"]\ntest = \"ds1\"\nepochs = 2\n"
         "variant = \"as-coded\"\noutput = \"leaky\"\noutput_init = 0.1\n\n[detect]\n\n" +
         sweep;
}

struct Scratch {
  efference::testing::TempDir dir{"efference-sweep", "job"};
  fs::path job = dir.path / "job.toml", data = dir.path / "data";
  std::string run(const std::string& out, const std::string& extra = "") const {
    return "run " + job.string() + " --data " + data.string() + " --out " +
           (dir.path / out).string() + " --quiet " + extra;
  }
};

TEST(Sweep, DetectionOnlyVariantIsTheBytesOfTrainingIt) {
  Scratch s;
  std::ofstream(s.job) << small_job("[sweep]\n\"detect.threshold\" = [0.001, 0.01]\n");
  const auto list = run_cli_output("run " + s.job.string() + " --list-variants", s.dir.path);
  ASSERT_EQ(list.code, 0) << list.err;
  EXPECT_EQ(list.out.find("threshold=0.001\ttrained\t-\t"), 0u) << list.out;
  EXPECT_NE(list.out.find("\nthreshold=0.01\tdetection-only\tthreshold=0.001\t"), std::string::npos)
      << list.out;

  const auto r = run_cli(s.run("sweep", "--threads 2"), s.dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path trained = s.dir.path / "sweep" / "threshold=0.001";
  const fs::path recounted = s.dir.path / "sweep" / "threshold=0.01";
  EXPECT_TRUE(fs::exists(trained / "exp1" / "run01" / "epochs" / "p0-e01.bin"));
  EXPECT_FALSE(fs::exists(recounted / "exp1"));  // not trained: no runs of its own
  EXPECT_TRUE(fs::exists(recounted / "analysis" / "tables" / "summary.txt"));
  EXPECT_NE(slurp(s.dir.path / "sweep" / "sweep.csv").find("threshold=0.01,detection-only,"),
            std::string::npos);

  // The same job without the sweep, trained at each threshold.
  std::ofstream(s.job) << small_job("");
  ASSERT_EQ(run_cli(s.run("at0.01", "--set detect.threshold=0.01"), s.dir.path).code, 0);
  ASSERT_EQ(run_cli(s.run("at0.001"), s.dir.path).code, 0);
  const std::string again = slurp(s.dir.path / "at0.01" / "metrics.csv");
  EXPECT_EQ(slurp(recounted / "metrics.csv"), again);
  EXPECT_EQ(slurp(trained / "metrics.csv"), slurp(s.dir.path / "at0.001" / "metrics.csv"));
  EXPECT_NE(again, slurp(trained / "metrics.csv"));  // the threshold changes the rows
  EXPECT_EQ(slurp(recounted / "analysis" / "tables" / "summary.txt"),
            slurp(s.dir.path / "at0.01" / "analysis" / "tables" / "summary.txt"));

  // Resumed: nothing left to do.
  std::ofstream(s.job) << small_job("[sweep]\n\"detect.threshold\" = [0.001, 0.01]\n");
  const auto resumed = run_cli("run " + s.job.string() + " --data " + s.data.string() + " --out " +
                                   (s.dir.path / "sweep").string() + " --resume",
                               s.dir.path);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("0 trained, 0 recounted from their parent's weights, 2 already "
                             "complete"),
            std::string::npos)
      << resumed.err;
  EXPECT_EQ(slurp(recounted / "metrics.csv"), again);

  // compare on the sweep: every finding's verdict for each variant.
  const fs::path cmp = s.dir.path / "cmp";
  const auto c = run_cli_output("compare " + (s.dir.path / "sweep").string() + " --paper " +
                                    EFFERENCE_SOURCE_DIR + "/analysis/paper.toml --out " +
                                    cmp.string() + " --no-figures",
                                s.dir.path);
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("threshold=0.01: "), std::string::npos) << c.out;
  const std::string csv = slurp(cmp / "robustness.csv");
  EXPECT_EQ(csv.find("variant,settings,kind,where,test,item,verdict,effect\n"), 0u);
  std::size_t a = 0, b = 0;
  for (std::size_t at = 0; (at = csv.find("\nthreshold=0.001,", at)) != std::string::npos; ++at)
    ++a;
  for (std::size_t at = 0; (at = csv.find("\nthreshold=0.01,", at)) != std::string::npos; ++at) ++b;
  EXPECT_GT(a, 0u);
  EXPECT_EQ(a, b);  // one row per finding and variant
  const std::string md = slurp(cmp / "robustness.md");
  EXPECT_NE(md.find("| kind | test | item | threshold=0.001 | threshold=0.01 |"), std::string::npos)
      << md;
}

TEST(Sweep, GridAndZipNameEveryCombination) {
  Scratch s;
  std::ofstream(s.job) << small_job(
      "[sweep]\n\"train.epochs\" = [1, 2]\n\"detect.threshold\" = [0.001, 0.002]\n");
  const auto grid = run_cli_output("run " + s.job.string() + " --list-variants", s.dir.path);
  ASSERT_EQ(grid.code, 0) << grid.err;
  // The last key fastest; each epochs value trains once, its other threshold is recounted.
  EXPECT_NE(grid.out.find("epochs=1,threshold=0.001\ttrained\t-\t"), std::string::npos);
  EXPECT_NE(grid.out.find("epochs=1,threshold=0.002\tdetection-only\tepochs=1,threshold=0.001"),
            std::string::npos);
  EXPECT_NE(grid.out.find("epochs=2,threshold=0.001\ttrained\t-\t"), std::string::npos);
  EXPECT_LT(grid.out.find("epochs=1,threshold=0.002"), grid.out.find("epochs=2,threshold=0.001"));

  std::ofstream(s.job) << small_job(
      "[sweep]\nmode = \"zip\"\n\"train.epochs\" = [1, 2]\n\"detect.threshold\" = [0.001, "
      "0.002]\n");
  const auto zip = run_cli_output("run " + s.job.string() + " --list-variants", s.dir.path);
  ASSERT_EQ(zip.code, 0) << zip.err;
  EXPECT_NE(zip.out.find("epochs=2,threshold=0.002\ttrained"), std::string::npos) << zip.out;
  EXPECT_EQ(zip.out.find("epochs=1,threshold=0.002"), std::string::npos) << zip.out;
}

TEST(Sweep, BadTablesNameFileLineAndKey) {
  Scratch s;
  const auto refused = [&](const std::string& sweep, const std::string& expect) {
    std::ofstream(s.job) << small_job(sweep);
    const auto r = run_cli(s.run("bad"), s.dir.path);
    EXPECT_EQ(r.code, 2) << sweep;
    EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(s.dir.path / "bad" / "sweep.csv"));
  };
  refused("[sweep]\nthreshold = [0.001]\n", "job.toml:22: sweep key 'threshold' must name");
  refused("[sweep]\n\"detect.threshold\" = 0.001\n", "expected a non-empty array of values");
  refused(
      "[sweep]\nmode = \"zip\"\n\"detect.threshold\" = [0.001, 0.002]\n\"train.epochs\" = [1]\n",
      "has 1 values, 'detect.threshold' has 2");
  refused("[sweep]\nmode = \"all\"\n\"detect.threshold\" = [0.001]\n", "mode");
  refused("[sweep]\n\"detect.threshhold\" = [0.001]\n", "unknown key 'detect.threshhold'");
}

}  // namespace
