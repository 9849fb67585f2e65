// Validation gaps of issue 13, item 8, through the binary: each case is refused with exit 2
// and a message naming what is wrong (and the file where there is one).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "common/run_cli.hpp"
#include "common/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using efference::testing::run_cli;
using efference::testing::slurp;

struct Case {
  std::string args, expect;
};

TEST(Validation, RefusedWithExitTwoAndAMessage) {
  efference::testing::TempDir dir("efference-validate", "cases");
  const std::string ds1 = std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds1.toml";
  const fs::path self = dir.path / "self.toml", hex = dir.path / "hex.csv",
                 one = dir.path / "one.csv", metrics = dir.path / "m.csv";
  fs::copy_file(ds1, self);
  std::ofstream(hex) << "group,value\na,0x10\na,2\nb,3\nb,4\n";
  std::ofstream(one) << "group,value\na,1\na,2\nc,4\n";
  std::ofstream(metrics) << "experiment,phase,run,epoch,condition,metric,value\n"
                            "1,0,0,0,WS9,markers,1\n";
  const fs::path foo = dir.path / "foo.csv", camera = dir.path / "camera.toml",
                 job = dir.path / "job.toml", single = dir.path / "single.h5";
  std::ofstream(foo) << "experiment,phase,run,epoch,condition,metric,value\n"
                        "1,0,0,0,-,foo,1\n";
  std::ofstream(camera) << "camera = 5\n\n[dataset]\nsamples = 20\n";
  std::ofstream(job) << "[run]\nreps = 2\n\n[[dataset]]\nname = \"ds1\"\nscenario = \"" << ds1
                     << "\"\n\n[train]\nexperiment = 1\nphases = [\"ds1\"]\ntest = \"ds1\"\n";
  // A collection of one sample: generated, but nothing can split it into train and test.
  ASSERT_EQ(
      run_cli("generate " + ds1 + " --out " + single.string() + " --samples 1 --quiet", dir.path)
          .code,
      0);
  const std::string x = " --out " + (dir.path / "x.h5").string() + " --samples 20";
  const std::string train = "train " + std::string(EFFERENCE_SOURCE_DIR) +
                            "/jobs/train_small.toml --out " + (dir.path / "t").string();
  const Case cases[] = {
      {"generate " + ds1 + x + " --seed 9223372036854775808", "expected an integer in [0, "},
      // The whole value is the number: strtoll took ' 5' and '+5' for 5.
      {"generate " + ds1 + x + " --seed ' 5'", "--seed: expected an integer in [0, "},
      {"generate " + ds1 + x + " --seed +5", "--seed: expected an integer in [0, "},
      {"preview " + hex.string() + " --out p --flow-max ' 1'", "expected a finite number"},
      {"preview " + hex.string() + " --out p --flow-max 0x1p3", "expected a finite number"},
      {"generate " + self.string() + " --out " + self.string(), "is the scenario file itself"},
      {"generate " + dir.path.string() + x, "is a directory, expected a TOML file"},
      {"generate " + ds1 + x + " --set flow=1", "key 'flow': expected a table"},
      {"stats yuen " + hex.string(), "hex.csv:2: value '0x10' of group 'a' is not a number"},
      {"stats yuen " + one.string(), "one.csv: group 'c' has 1 value(s)"},
      {"stats t1way " + dir.path.string(), "is a directory, expected a file"},
      {"preview " + hex.string() + " --out p --flow-max nan", "expected a finite number"},
      {"analyse " + metrics.string() + " --out a", "m.csv:2: condition 'WS9'"},
      {"generate " + ds1 + " --out " + (dir.path / "x.h5").string() + " --set dataset=1",
       "--set dataset=1: key 'dataset': expected a table"},
      {"generate " + camera.string() + " --out " + (dir.path / "x.h5").string(),
       "camera.toml:1: key 'camera': expected a table"},
      {"generate " + ds1 + x + " --set 'dataset.seed=3\nx = 4'",
       "expected an integer, got \"3\nx = 4\""},
      {"preview " + single.string() + " --out p --flow-max -1", "--flow-max must be >= 0"},
      {"analyse " + foo.string() + " --out a", "foo.csv:2: unknown metric 'foo'"},
      // Checked before the job's dataset is generated (no data/ afterwards).
      {"run " + job.string() + " --out " + (dir.path / "o").string() + " --data " +
           (dir.path / "data").string() + " --runs 5:6",
       "--runs '5:6': beyond the last run"},
      {train + " --set train.phases='[\"" + dir.path.string() +
           "\"]' --set train.test=" + single.string(),
       dir.path.string() + ": file: is a directory, expected an HDF5 file"},
      {"markers " + single.string(), "single.h5: a collection needs at least 2 samples to split"},
  };
  for (const Case& c : cases) {
    const auto r = run_cli(c.args, dir.path);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_EQ(slurp(self), slurp(ds1));
  EXPECT_FALSE(fs::exists(dir.path / "x.h5"));
  EXPECT_FALSE(fs::exists(dir.path / "data"));
}

// A failed PyTorch peer is reported by its exit code, not the raw wait status (exit 2 used
// to read "exit 512"), and a peer killed by a signal (the OOM killer's 9) as killed: it runs
// under exec, so no shell turns the signal into exit status 137.
TEST(Validation, AFailedPeerSaysHowItFailed) {
  efference::testing::TempDir dir("efference-validate", "peer");
  const Case cases[] = {
      {"import sys\nsys.exit(2)\n", "peer exited with 2: "},
      {"import os, signal\nos.kill(os.getpid(), signal.SIGKILL)\n", "peer was killed by signal 9"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const fs::path peer = dir.path / ("peer" + std::to_string(i++) + ".py");
    std::ofstream(peer) << c.args;
    const auto r = run_cli(
        "bench train --samples 64 --warmup 1 --peer --peer-script " + peer.string(), dir.path);
    EXPECT_EQ(r.code, 74) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
  }
}

}  // namespace
