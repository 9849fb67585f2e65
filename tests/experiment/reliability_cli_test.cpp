// Through the binary: nothing outside OUT is touched and nothing inside it is lost. Links
// planted at the names the program creates are never followed; outputs that read their own
// input, the root directory or a locked job's folder are refused; analyse and compare swap
// their outputs in one rename, so a kill at any rename leaves the old set or the new one;
// SIGTERM, SIGINT and SIGHUP stop alike (exit 75, no temporaries); a tampered cache is
// refused naming the dataset; two PID namespaces share one --data.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "common/run_cli.hpp"
#include "common/scratch.hpp"
#include "report/synthetic_metrics.hpp"

namespace {

namespace fs = std::filesystem;
using efference::testing::run_cli;
using efference::testing::slurp;

struct Fixture {
  efference::testing::TempDir dir{"efference-reliable",
                                  ::testing::UnitTest::GetInstance()->current_test_info()->name()};
  fs::path job = dir.path / "run.toml";
  Fixture() {
    std::ofstream(job) << "[[dataset]]\nname = \"ds1\"\nscenario = \"" << EFFERENCE_SOURCE_DIR
                       << "/datasets/ds1.toml\"\nsamples = 200\n"
                       << "set = [\"dataset.episode_samples=100\"]\n\n[run]\nreps = 3\n\n"
                       << "[train]\nexperiment = 1\nphases = [\"ds1\"]\ntest = \"ds1\"\n"
                       << "epochs = 1\n";
  }
  std::string run(const fs::path& out, const fs::path& data, const std::string& more = "") const {
    return "run " + job.string() + " --out " + out.string() + " --data " + data.string() +
           " --threads 1 --quiet --reps 1 " + more;
  }
};

// Every regular file under `dir`, by relative name.
std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> m;
  if (!fs::exists(dir)) return m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) m[e.path().lexically_relative(dir).string()] = slurp(e.path());
  return m;
}

// The names in `dir` that look like temporaries.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> t;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos)
      t.push_back(e.path().string());
  return t;
}

// Runs `efference args` with the rename shim preloaded and `env` set; returns the exit
// status (-signal if killed). Under AddressSanitizer the shim comes before the sanitizer's
// runtime in the library list, which ASan refuses unless told that the order is intended.
int run_with_shim(const std::string& args, const std::string& env, const fs::path& err) {
  const std::string cmd = env + " ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=1" +
                          " LD_PRELOAD=" + std::string(EFFERENCE_RENAME_SHIM) + " " +
                          EFFERENCE_BINARY + " " + args + " > /dev/null 2> " + err.string();
  const int rc = std::system(("sh -c '" + cmd + "'").c_str());
  if (!WIFEXITED(rc)) return -1;
  const int code = WEXITSTATUS(rc);
  return code > 128 ? -(code - 128) : code;  // the shell reports a killed child as 128+N
}

int count_lines(const fs::path& p) {
  const std::string s = slurp(p);
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

TEST(Reliability, LinksPlantedAtEveryNameInAWorldWritableOutAreNotFollowed) {
  Fixture f;
  const fs::path out = f.dir.path / "out", data = f.dir.path / "data";
  // The dataset's final name, learnt from a first run elsewhere.
  ASSERT_EQ(run_cli(f.run(f.dir.path / "first", data), f.dir.path).code, 0);
  fs::path dataset;
  for (const auto& e : fs::directory_iterator(data)) dataset = e.path();
  ASSERT_FALSE(dataset.empty());
  const fs::path data2 = f.dir.path / "data2";
  fs::create_directories(data2);
  fs::create_directories(out / "exp1" / "run00");
  for (const fs::path& d : {out, out / "exp1", out / "exp1" / "run00", data2})
    fs::permissions(d, fs::perms::all);  // world-writable, as a shared /tmp/... folder
  // One victim per planted name: a root-only file outside OUT.
  const std::vector<fs::path> names = {out / ".lock",
                                       out / "job.toml",
                                       out / "metrics.csv",
                                       out / "exp1" / "run00" / "checkpoint.bin",
                                       out / "exp1" / "run00" / "metrics.csv",
                                       out / "analysis",
                                       data2 / dataset.filename()};
  std::vector<fs::path> victims;
  for (std::size_t i = 0; i < names.size(); ++i) {
    victims.push_back(f.dir.path / ("victim" + std::to_string(i)));
    std::ofstream(victims.back()) << "secret " << i;
    fs::permissions(victims.back(), fs::perms::owner_read | fs::perms::owner_write);
  }
  auto untouched = [&] {
    for (std::size_t i = 0; i < victims.size(); ++i)
      EXPECT_EQ(slurp(victims[i]), "secret " + std::to_string(i)) << names[i] << " was followed";
  };
  // The lock first: a job refuses a lock that is a link.
  fs::create_symlink(victims[0], names[0]);
  auto r = run_cli(f.run(out, data), f.dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_NE(r.err.find("symbolic link"), std::string::npos) << r.err;
  untouched();
  fs::remove(names[0]);
  // A run's lock of one run (an array task's).
  fs::create_symlink(victims[0], out / ".lock.run00");
  r = run_cli(f.run(out, data, "--stage train --runs 0:1"), f.dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  untouched();
  fs::remove(out / ".lock.run00");
  // A run's folder planted as a link to a folder elsewhere: refused, nothing written there.
  const fs::path elsewhere = f.dir.path / "elsewhere", out_b = f.dir.path / "out_b";
  fs::create_directories(elsewhere);
  fs::create_directories(out_b);
  fs::create_directory_symlink(elsewhere, out_b / "exp1");
  r = run_cli(f.run(out_b, data), f.dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_TRUE(fs::is_empty(elsewhere));
  // A dataset's name planted in --data: read (and refused), never written through.
  fs::create_symlink(victims.back(), names.back());
  r = run_cli(f.run(f.dir.path / "other", data2), f.dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  untouched();
  // The final names: each is replaced by the new file, its link's target is left alone;
  // the analysis folder, a link, is refused.
  for (std::size_t i = 1; i + 1 < names.size(); ++i) fs::create_symlink(victims[i], names[i]);
  r = run_cli(f.run(out, data), f.dir.path);
  untouched();
  for (std::size_t i = 1; i + 2 < names.size(); ++i)
    EXPECT_FALSE(fs::is_symlink(names[i])) << names[i] << " still a link";
  EXPECT_EQ(r.code, 74) << r.err;  // the analysis folder is a link
  EXPECT_NE(r.err.find("not a directory"), std::string::npos) << r.err;
  EXPECT_TRUE(temporaries(out).empty());
}

TEST(Reliability, CompareRefusesTheRootItsInputAndALockedFolder) {
  Fixture f;
  const fs::path repro = fs::path(EFFERENCE_SOURCE_DIR) / "analysis" / "reproduction" / "quick";
  const std::string paper = std::string(EFFERENCE_SOURCE_DIR) + "/analysis/paper.toml";
  const fs::path in = f.dir.path / "in";
  fs::create_directories(in / "exp1+2+3");
  fs::copy_file(repro / "exp1+2+3" / "metrics.csv", in / "exp1+2+3" / "metrics.csv");
  std::ofstream(in / "notes.txt") << "mine";
  const auto before = contents(in);
  const auto compare = [&](const fs::path& out) {
    return run_cli(
        "compare " + in.string() + " --paper " + paper + " --out " + out.string() + " --no-figures",
        f.dir.path);
  };
  // The root: refused at once, not an endless walk up the path.
  auto r = compare("/");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("root directory"), std::string::npos) << r.err;
  // Its own input, or a folder holding it.
  for (const fs::path& out : {in, in / ".", f.dir.path}) {
    r = compare(out);
    EXPECT_EQ(r.code, 2) << out << ": " << r.err;
    EXPECT_NE(r.err.find("input"), std::string::npos) << r.err;
  }
  EXPECT_EQ(contents(in), before);
  // A folder a running job holds.
  const fs::path busy = f.dir.path / "busy";
  fs::create_directories(busy);
  std::ofstream(busy / "metrics.csv") << "x";
  const int fd = ::open((busy / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  r = compare(busy);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("in use by another efference job"), std::string::npos) << r.err;
  ::close(fd);
  // Unlocked, a folder of other files is still not replaced.
  r = compare(busy);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("holds metrics.csv"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(busy / "metrics.csv"), "x");
  // analyse alike: its --out may not hold its input.
  r = run_cli("analyse " + (in / "exp1+2+3" / "metrics.csv").string() + " --out " +
                  (in / "exp1+2+3").string(),
              f.dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(contents(in), before);
  // Empty names are usage errors.
  EXPECT_EQ(compare("''").code, 2);
  EXPECT_EQ(run_cli(f.run("''", f.dir.path / "d"), f.dir.path).code, 2);
  r = run_cli(f.run(f.dir.path / "o", "''"), f.dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--data: expected DIR, got an empty value"), std::string::npos) << r.err;
}

// Kills the command at its Nth rename, before and after it, for every N it makes: the
// output is then the old set or the new one, never a mix, and the next run cleans up.
void kill_at_every_rename(const fs::path& work, const std::string& old_args,
                          const std::string& new_args, const fs::path& out) {
  const fs::path err = work / "err.txt", log = work / "renames.txt";
  ASSERT_EQ(run_with_shim(new_args, "", err), 0) << slurp(err);
  const auto fresh = contents(out);
  ASSERT_EQ(run_with_shim(old_args, "", err), 0) << slurp(err);
  const auto old = contents(out);
  ASSERT_NE(old, fresh);
  fs::remove(log);
  ASSERT_EQ(run_with_shim(new_args, "EFFERENCE_TEST_RENAME_LOG=" + log.string(), err), 0);
  const int renames = count_lines(log);
  ASSERT_GE(renames, 2);
  for (int n = 1; n <= renames; ++n)
    for (const char* after : {"0", "1"}) {
      ASSERT_EQ(run_with_shim(old_args, "", err), 0) << slurp(err);
      const int rc = run_with_shim(
          new_args,
          "EFFERENCE_TEST_SIGNAL_AT=" + std::to_string(n) + " EFFERENCE_TEST_SIGNAL_AFTER=" + after,
          err);
      EXPECT_EQ(rc, -SIGKILL) << "rename " << n;
      const auto now = contents(out);
      EXPECT_TRUE(now == old || now == fresh) << "a mix after a kill at rename " << n
                                              << (after[0] == '1' ? " (after it)" : " (before it)");
    }
  // A later run removes what the killed ones left beside OUT.
  ASSERT_EQ(run_with_shim(new_args, "", err), 0) << slurp(err);
  EXPECT_EQ(contents(out), fresh);
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(Reliability, AnalyseIsTheOldOutputOrTheNewAfterAKillAtEveryRename) {
  Fixture f;
  const fs::path csv = f.dir.path / "in" / "metrics.csv", out = f.dir.path / "out" / "analysis";
  fs::create_directories(csv.parent_path());
  fs::create_directories(out.parent_path());
  std::ofstream(csv) << efference::testing::synthetic_metrics();
  const std::string args = "analyse " + csv.string() + " --out " + out.string();
  kill_at_every_rename(f.dir.path, args + " --tr 0.2", args + " --tr 0.1", out);
}

TEST(Reliability, CompareIsTheOldOutputOrTheNewAfterAKillAtEveryRename) {
  Fixture f;
  const fs::path repro = fs::path(EFFERENCE_SOURCE_DIR) / "analysis" / "reproduction" / "quick";
  const std::string args = "compare " + repro.string() + " --paper " + EFFERENCE_SOURCE_DIR +
                           "/analysis/paper.toml --no-figures --out " +
                           (f.dir.path / "cmp").string();
  kill_at_every_rename(f.dir.path, args + " --tr 0.2", args + " --tr 0.1", f.dir.path / "cmp");
}

TEST(Reliability, StopSignalsExitSeventyFiveAndLeaveNoTemporaries) {
  Fixture f;
  const fs::path csv = f.dir.path / "in" / "metrics.csv", out = f.dir.path / "out";
  fs::create_directories(csv.parent_path());
  std::ofstream(csv) << efference::testing::synthetic_metrics();
  const fs::path err = f.dir.path / "err.txt";
  const std::string args = "analyse " + csv.string() + " --out " + out.string();
  ASSERT_EQ(run_with_shim(args + " --tr 0.2", "", err), 0) << slurp(err);
  const auto old = contents(out);
  // The signal arrives while the tables are written (at their second rename).
  for (const auto& [sig, name] : std::vector<std::pair<int, std::string>>{
           {SIGTERM, "SIGTERM"}, {SIGINT, "SIGINT"}, {SIGHUP, "SIGHUP"}}) {
    const int rc = run_with_shim(
        args, "EFFERENCE_TEST_SIGNAL_AT=2 EFFERENCE_TEST_SIGNAL=" + std::to_string(sig), err);
    const std::string e = slurp(err);
    EXPECT_EQ(rc, 75) << name << ": " << e;
    EXPECT_NE(e.find("stopped by " + name), std::string::npos) << e;
    EXPECT_EQ(contents(out), old);
    for (const auto& p : fs::directory_iterator(f.dir.path))
      EXPECT_EQ(p.path().filename().string().find(".tmp."), std::string::npos) << p.path();
  }
  // generate: its own words, no epochs and no --resume.
  const fs::path h5 = f.dir.path / "g.h5";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = "exec " + std::string(EFFERENCE_BINARY) + " generate " +
                            EFFERENCE_SOURCE_DIR + "/datasets/ds1.toml --out " + h5.string() +
                            " --samples 4000 --threads 1 --quiet 2> " + err.string();
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(pid, SIGHUP);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  const std::string e = slurp(err);
  EXPECT_EQ(WEXITSTATUS(status), 75) << e;
  EXPECT_NE(e.find("stopped by SIGHUP"), std::string::npos) << e;
  EXPECT_EQ(e.find("epoch"), std::string::npos) << e;
  EXPECT_EQ(e.find("--resume"), std::string::npos) << e;
  EXPECT_TRUE(temporaries(f.dir.path).empty());
}

// A stand-in interpreter that records its pid and sleeps (or fails).
fs::path fake_python(const fs::path& dir, const std::string& body) {
  const fs::path p = dir / "python";
  std::ofstream(p) << "#!/bin/sh\necho $$ > " << (dir / "child.pid").string() << "\n" << body;
  fs::permissions(p, fs::perms::owner_all);
  return p;
}

TEST(Reliability, ComparesFigureScriptNeverOutlivesItAndItsFailureHasACode) {
  Fixture f;
  const fs::path repro = fs::path(EFFERENCE_SOURCE_DIR) / "analysis" / "reproduction" / "quick";
  const fs::path err = f.dir.path / "err.txt";
  const auto args = [&](const fs::path& python) {
    return "compare " + repro.string() + " --paper " + EFFERENCE_SOURCE_DIR +
           "/analysis/paper.toml --out " + (f.dir.path / "cmp").string() + " --python " +
           python.string();
  };
  // A failing script: exit 69, documented, naming it.
  auto r = run_cli(args(fake_python(f.dir.path, "exit 1\n")), f.dir.path);
  EXPECT_EQ(r.code, 69) << r.err;
  EXPECT_NE(r.err.find("the figure script failed (exit 1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(f.dir.path / "cmp"));
  for (const int sig : {SIGTERM, SIGKILL}) {
    fs::remove(f.dir.path / "child.pid");
    const fs::path python = fake_python(f.dir.path, "exec sleep 60\n");
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string cmd =
          "exec " + std::string(EFFERENCE_BINARY) + " " + args(python) + " 2> " + err.string();
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (slurp(f.dir.path / "child.pid").empty() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const pid_t child = static_cast<pid_t>(std::stol("0" + slurp(f.dir.path / "child.pid")));
    ASSERT_GT(child, 0);
    ::kill(pid, sig);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    if (sig == SIGTERM) {
      ASSERT_TRUE(WIFEXITED(status));
      EXPECT_EQ(WEXITSTATUS(status), 75) << slurp(err);
    }
    bool gone = false;
    for (int i = 0; i < 250 && !gone; ++i) {
      gone = ::kill(child, 0) != 0 && errno == ESRCH;
      if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_TRUE(gone) << "the figure script " << child << " outlived compare (signal " << sig
                      << ")";
    if (!gone) ::kill(child, SIGKILL);
  }
}

// Overwrites one byte of the first chunk of `obj`, past HDF5's reach: the bytes on disk.
void tamper(const fs::path& file, const char* obj) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, obj, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  const hid_t space = H5Dget_space(d);
  hsize_t offset[3] = {0, 0, 0};
  unsigned mask = 0;
  haddr_t addr = 0;
  hsize_t size = 0;
  ASSERT_GE(H5Dget_chunk_info(d, space, 0, offset, &mask, &addr, &size), 0);
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  const int fd = ::open(file.c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  unsigned char b = 0;
  const off_t at = static_cast<off_t>(addr + size / 2);
  ASSERT_EQ(::pread(fd, &b, 1, at), 1);
  b ^= 0x5a;
  ASSERT_EQ(::pwrite(fd, &b, 1, at), 1);
  ::close(fd);
}

TEST(Reliability, ATamperedCacheIsRefusedNamingTheDataset) {
  Fixture f;
  const fs::path data = f.dir.path / "data";
  auto r = run_cli(f.run(f.dir.path / "a", data), f.dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  // Provenance: the runs and samples that ran, not only the job file's.
  const std::string job = slurp(f.dir.path / "a" / "job.toml");
  EXPECT_NE(job.find("# as run: reps = 1 (--reps 1)"), std::string::npos) << job;
  EXPECT_NE(job.find(", 200 samples"), std::string::npos) << job;
  fs::path file;
  for (const auto& e : fs::directory_iterator(data)) file = e.path();
  const fs::path pristine = f.dir.path / "pristine.h5";
  fs::copy_file(file, pristine);
  for (const char* obj : {"/background/image_hi", "/samples/flow"}) {
    fs::copy_file(pristine, file, fs::copy_options::overwrite_existing);
    tamper(file, obj);
    r = run_cli(f.run(f.dir.path / "b", data), f.dir.path);
    EXPECT_EQ(r.code, 2) << obj << ": " << r.err;
    EXPECT_NE(r.err.find(std::string(obj) + ": read failed: its checksum does not match"),
              std::string::npos)
        << r.err;
  }
}

TEST(Reliability, LimitsAreCheckedUpFront) {
  Fixture f;
  const fs::path h5 = f.dir.path / "x.h5";
  const std::string gen =
      "generate " + std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds1.toml --out " + h5.string();
  auto r = run_cli(gen + " --samples 100000000 --quiet", f.dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_NE(r.err.find("100000000 samples need at least"), std::string::npos) << r.err;
  EXPECT_TRUE(temporaries(f.dir.path).empty());
  r = run_cli(gen + " --samples 20 --set dataset.episode_samples=20 --threads 1000 --quiet",
              f.dir.path);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("note: --threads 1000, but"), std::string::npos) << r.err;
}

TEST(Reliability, TwoPidNamespacesGenerateIntoOneData) {
  if (::geteuid() != 0) GTEST_SKIP() << "not root: cannot unshare a PID namespace";
  if (std::system("unshare -pf --mount-proc true > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "unshare -pf --mount-proc is not available";
  Fixture f;
  const fs::path data = f.dir.path / "data";
  fs::create_directories(data);
  // Both start at once; each is process 1 or 2 of its namespace.
  const std::string one = "unshare -pf --mount-proc " + std::string(EFFERENCE_BINARY) + " " +
                          f.run(f.dir.path / "o", data, "--stage generate");
  const std::string cmd = "(" + one + " 2> " + (f.dir.path / "a.txt").string() + "; echo $? > " +
                          (f.dir.path / "a.rc").string() + ") & (" + one + " 2> " +
                          (f.dir.path / "b.txt").string() + "; echo $? > " +
                          (f.dir.path / "b.rc").string() + ") & wait";
  ASSERT_EQ(std::system(("sh -c '" + cmd + "'").c_str()), 0);
  EXPECT_EQ(slurp(f.dir.path / "a.rc"), "0\n") << slurp(f.dir.path / "a.txt");
  EXPECT_EQ(slurp(f.dir.path / "b.rc"), "0\n") << slurp(f.dir.path / "b.txt");
  int files = 0;
  for (const auto& e : fs::directory_iterator(data)) {
    ++files;
    EXPECT_EQ(e.path().extension(), ".h5") << e.path();
  }
  EXPECT_EQ(files, 1);
  EXPECT_EQ(run_cli(f.run(f.dir.path / "o", data), f.dir.path).code, 0);
}

}  // namespace
