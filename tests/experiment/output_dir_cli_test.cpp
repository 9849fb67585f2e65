// An output directory one job owns (issue 13, items 3, 5, 9 and SIGTERM), through the binary:
// the provenance of a good output survives a refused command, a locked --out refuses a
// second job, filesystem failures are I/O errors naming the path, SIGTERM leaves the last
// complete epoch and exit 75 with --resume ending in the same bytes, and leftovers of killed
// or failed runs are cleaned up or kept consistent.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>

#include "common/mounts.hpp"
#include "common/run_cli.hpp"
#include "common/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using efference::testing::Mount;
using efference::testing::run_cli;
using efference::testing::slurp;

struct Fixture {
  efference::testing::TempDir dir{"efference-outdir",
                                  ::testing::UnitTest::GetInstance()->current_test_info()->name()};
  fs::path data = dir.path / "ds1.h5", job = dir.path / "train.toml",
           run_job = dir.path / "run.toml";
  Fixture() {
    const auto r =
        run_cli("generate " + std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds1.toml --out " +
                    data.string() + " --samples 200 --set dataset.episode_samples=100 --quiet",
                dir.path);
    EXPECT_EQ(r.code, 0) << r.err;
    std::ofstream(job) << "[train]\nexperiment = 1\nphases = [\"" << data.string()
                       << "\"]\ntest = \"" << data.string() << "\"\nepochs = 3\n";
    std::ofstream(run_job) << "[[dataset]]\nname = \"ds1\"\nscenario = \"" << EFFERENCE_SOURCE_DIR
                           << "/datasets/ds1.toml\"\nsamples = 200\n"
                           << "set = [\"dataset.episode_samples=100\"]\n\n[train]\nexperiment = 1\n"
                           << "phases = [\"ds1\"]\ntest = \"ds1\"\nepochs = 1\n";
  }
  std::string run(const fs::path& out, const fs::path& data_dir) const {
    return "run " + run_job.string() + " --out " + out.string() + " --data " + data_dir.string() +
           " --threads 1 --quiet";
  }
  std::string train(const fs::path& out, const std::string& more = "") const {
    return "train " + job.string() + " --out " + out.string() + " --threads 1 --quiet " + more;
  }
};

// Sample 3's joint 2 set to 3e38: finite, but beyond what a hinge can read. The reader finds
// it only when it reads the samples, after the checks of the file's attributes.
void spoil_a_joint(const fs::path& file) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0) << file;
  const hid_t d = H5Dopen2(f, "/samples/joints", H5P_DEFAULT);
  const hid_t space = H5Dget_space(d);
  const hsize_t start[2] = {3, 2}, count[2] = {1, 1};
  H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hid_t mem = H5Screate_simple(2, count, nullptr);
  const float v = 3e38f;
  EXPECT_GE(H5Dwrite(d, H5T_NATIVE_FLOAT, mem, space, H5P_DEFAULT, &v), 0);
  H5Sclose(mem);
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
}

TEST(OutputDir, RefusedCommandsKeepTheProvenance) {
  Fixture f;
  const fs::path out = f.dir.path / "out";
  ASSERT_EQ(run_cli(f.train(out), f.dir.path).code, 0);
  const std::string config = slurp(out / "train_config.toml");
  // A resume with another configuration, and a missing dataset: refused before writing.
  auto r = run_cli(f.train(out, "--resume --set train.lr=0.002"), f.dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("written for another configuration"), std::string::npos) << r.err;
  r = run_cli(f.train(out, "--set train.test=" + (f.dir.path / "nope.h5").string()), f.dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("nope.h5"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out / "train_config.toml"), config);
  // A dataset whose values the reader refuses: refused before the record is written too.
  const fs::path bad = f.dir.path / "bad.h5";
  fs::copy_file(f.data, bad);
  spoil_a_joint(bad);
  r = run_cli(f.train(out, "--set train.phases='[\"" + bad.string() + "\"]'"), f.dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("bad.h5: /samples/joints of sample 3, joint 2"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out / "train_config.toml"), config);

  // The same for `run` and its job.toml: its dataset spoiled after a good run.
  const fs::path run_out = f.dir.path / "run", data = f.dir.path / "data";
  ASSERT_EQ(run_cli(f.run(run_out, data), f.dir.path).code, 0);
  const std::string job = slurp(run_out / "job.toml");
  for (const auto& e : fs::directory_iterator(data)) spoil_a_joint(e.path());
  r = run_cli(f.run(run_out, data) + " --set train.lr=0.002", f.dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("/samples/joints of sample 3"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(run_out / "job.toml"), job);
}

TEST(OutputDir, ASecondJobOnTheSameOutIsRefused) {
  Fixture f;
  const fs::path out = f.dir.path / "out";
  fs::create_directories(out);
  // This process plays the first job: it holds the lock as a running train would.
  const int fd = ::open((out / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  for (const std::string& cmd : {f.train(out), f.run(out, f.dir.path / "data")}) {
    const auto r = run_cli(cmd, f.dir.path);
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("is in use by another efference job"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(out / "train_config.toml"));
  EXPECT_FALSE(fs::exists(f.dir.path / "data"));  // refused before generating
  ::close(fd);
  EXPECT_EQ(run_cli(f.train(out), f.dir.path).code, 0);
}

TEST(OutputDir, FilesystemFailuresAreIoErrorsNamingThePath) {
  Fixture f;
  const fs::path file = f.dir.path / "a-file";
  std::ofstream(file) << "x";
  auto r = run_cli(f.train(file), f.dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_NE(r.err.find(file.string() + " exists and is not a directory"), std::string::npos)
      << r.err;
  r = run_cli(f.run(f.dir.path / "o", file), f.dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
  r = run_cli(f.run(file, f.dir.path / "data"), f.dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_NE(r.err.find(file.string() + " exists and is not a directory"), std::string::npos)
      << r.err;

  const fs::path ro = f.dir.path / "ro";
  fs::create_directories(ro);
  Mount m = Mount::read_only(ro);
  if (!m.ok()) GTEST_SKIP() << m.why();
  r = run_cli(f.train(ro / "out"), f.dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_NE(r.err.find((ro / "out").string() + ": Read-only file system"), std::string::npos)
      << r.err;
  r = run_cli(f.run(ro / "out", f.dir.path / "data"), f.dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_NE(r.err.find((ro / "out").string() + ": Read-only file system"), std::string::npos)
      << r.err;
}

// issue 13, item 1: `run --data` on a full disk crashed at exit like `generate` (exit 139).
TEST(OutputDir, RunWithItsDataOnAFullDiskExitsSeventyFour) {
  Fixture f;
  const fs::path t = f.dir.path / "t";
  Mount m = Mount::tmpfs(t, "1m");  // the job's 200 samples take about 1.7 MB
  if (!m.ok()) GTEST_SKIP() << m.why();
  const auto r = run_cli(f.run(f.dir.path / "out", t / "data"), f.dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_NE(r.err.find((t / "data").string() + "/ds1-"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("disk full"), std::string::npos) << r.err;
  for (const auto& e : fs::directory_iterator(t / "data")) ADD_FAILURE() << "left " << e.path();
}

TEST(OutputDir, SigtermLeavesTheLastEpochAndResumeEndsInTheSameBytes) {
  Fixture f;
  const fs::path a = f.dir.path / "a", b = f.dir.path / "b";
  const std::string more = "--set train.epochs=8";
  ASSERT_EQ(run_cli(f.train(a, more), f.dir.path).code, 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = "exec " + std::string(EFFERENCE_BINARY) + " " + f.train(b, more) +
                            " 2> " + (f.dir.path / "term.txt").string();
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Stop it once its first epoch is on disk.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(b / "exp1" / "run00" / "checkpoint.bin") &&
         std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ::kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  const std::string err = slurp(f.dir.path / "term.txt");
  if (WEXITSTATUS(status) == 0) GTEST_SKIP() << "finished before SIGTERM arrived";
  EXPECT_EQ(WEXITSTATUS(status), 75) << err;
  EXPECT_NE(err.find("stopped by SIGTERM"), std::string::npos) << err;
  const auto r = run_cli(f.train(b, more + " --resume"), f.dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(a / "metrics.csv"), slurp(b / "metrics.csv"));
  EXPECT_EQ(slurp(a / "exp1" / "run00" / "checkpoint.bin"),
            slurp(b / "exp1" / "run00" / "checkpoint.bin"));
}

TEST(OutputDir, StaleTemporaryOfAGoneProcessIsRemoved) {
  Fixture f;
  // This host's and PID namespace's, of a process that is gone; another host's is kept.
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  std::string ns;
  for (char c : fs::read_symlink("/proc/self/ns/pid").string())
    if (c >= '0' && c <= '9') ns.push_back(c);
  const fs::path stale =
      f.dir.path / ("ds1.h5.tmp.999999999.0123456789abcdef." + ns + "." + std::string(host));
  const fs::path other = f.dir.path / ("ds1.h5.tmp.999999999.0123456789abcdef." + ns + ".other");
  ASSERT_NE(::kill(999999999, 0), 0);
  std::ofstream(stale) << "half";
  std::ofstream(other) << "half";
  const auto r =
      run_cli("generate " + std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds1.toml --out " +
                  f.data.string() + " --samples 20 --set dataset.episode_samples=20 --quiet",
              f.dir.path);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_NE(r.err.find("removed " + stale.string()), std::string::npos) << r.err;
}

TEST(OutputDir, DiskFullAtACheckpointKeepsMetricsAndCheckpointTogether) {
  Fixture f;
  const fs::path t = f.dir.path / "t";
  // A checkpoint is 3.7 MB and is written beside the previous one: epoch 1 fits, epoch 2
  // does not.
  Mount m = Mount::tmpfs(t, "5500k");
  if (!m.ok()) GTEST_SKIP() << m.why();
  const auto r = run_cli(f.train(t / "out"), f.dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  const std::string metrics = slurp(t / "out" / "exp1" / "run00" / "metrics.csv");
  EXPECT_NE(metrics.find("\n1,0,0,0,-,train_loss,"), std::string::npos) << metrics;
  EXPECT_EQ(metrics.find("\n1,0,0,1,"), std::string::npos) << metrics;
  EXPECT_TRUE(fs::exists(t / "out" / "exp1" / "run00" / "checkpoint.bin"));
}

}  // namespace
