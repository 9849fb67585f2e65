#include "core/atomic_file.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <filesystem>
#include <fstream>

#include "common/scratch.hpp"
#include "core/atomic_dir.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"

namespace fs = std::filesystem;

TEST(AtomicFile, UncommittedLeavesOldFileAndNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / "efference_atomic_test";
  fs::create_directories(dir);
  const fs::path target = dir / "out.txt";
  efference::write_file_atomic(target, "old");
  fs::path temp;
  {
    efference::AtomicFile f(target);
    temp = f.temp_path();
    std::ofstream(temp) << "half-written";
    // destroyed without commit, as when a job throws mid-write
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_EQ(efference::read_file(target), "old");
  efference::write_file_atomic(target, "new");
  EXPECT_EQ(efference::read_file(target), "new");
  fs::remove_all(dir);
}

TEST(AtomicFile, MissingDirectoryIsAnIoError) {
  EXPECT_THROW(efference::AtomicFile("/nonexistent-dir-efference/x.h5"), efference::IoError);
}

namespace {

std::string this_host_for_test() {
  char buf[256] = {};
  ::gethostname(buf, sizeof buf - 1);
  std::string h(buf);
  if (h.size() > 64) h.resize(64);
  for (char& c : h)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return h;
}

std::string pid_namespace_for_test() {
  const std::string link = fs::read_symlink("/proc/self/ns/pid").string();
  std::string d;
  for (char c : link)
    if (c >= '0' && c <= '9') d.push_back(c);
  return d;
}

}  // namespace

TEST(AtomicFile, TemporaryNamesAreUniqueAcrossHostsAndNamespaces) {
  const fs::path a = efference::temp_name("/x/out.h5"), b = efference::temp_name("/x/out.h5");
  EXPECT_NE(a, b);
  const std::string want = "out.h5.tmp." + std::to_string(::getpid()) + ".";
  EXPECT_EQ(a.filename().string().rfind(want, 0), 0u) << a;
  const std::string tail = "." + pid_namespace_for_test() + "." + this_host_for_test();
  EXPECT_EQ(a.string().substr(a.string().size() - tail.size()), tail) << a;
}

TEST(AtomicFile, ANamePlantedBeforehandIsNeverOpened) {
  efference::testing::TempDir t("efference-core", "planted");
  const fs::path victim = t.path / "victim", link = t.path / "name";
  std::ofstream(victim) << "secret";
  fs::create_symlink(victim, link);
  EXPECT_THROW(efference::create_new_file(link), efference::IoError);
  fs::create_symlink(t.path / "nowhere", t.path / "dangling");
  EXPECT_THROW(efference::create_new_file(t.path / "dangling"), efference::IoError);
  EXPECT_FALSE(fs::exists(t.path / "nowhere"));
  EXPECT_EQ(efference::testing::slurp(victim), "secret");
  // The final name a link: replaced by the file, the link's target untouched.
  efference::write_file_atomic(link, "new");
  EXPECT_FALSE(fs::is_symlink(link));
  EXPECT_EQ(efference::testing::slurp(link), "new");
  EXPECT_EQ(efference::testing::slurp(victim), "secret");
}

TEST(AtomicFile, OnlyThisHostsTemporariesOfGoneProcessesAreRemoved) {
  efference::testing::TempDir t("efference-core", "stale");
  const fs::path target = t.path / "d.h5";
  ASSERT_NE(::kill(999999999, 0), 0);
  const std::string ns = pid_namespace_for_test(), host = this_host_for_test();
  const fs::path gone = t.path / ("d.h5.tmp.999999999.0123456789abcdef." + ns + "." + host),
                 other_host = t.path / ("d.h5.tmp.999999999.0123456789abcdef." + ns + ".elsewhere"),
                 other_ns = t.path / ("d.h5.tmp.999999999.0123456789abcdef.1." + host),
                 alive = t.path / ("d.h5.tmp.1.0123456789abcdef." + ns + "." + host),
                 old_form = t.path / "d.h5.tmp.999999999";
  for (const fs::path& p : {gone, other_host, other_ns, alive, old_form}) std::ofstream(p) << "x";
  fs::create_directories(t.path / ("d.h5.tmp.999999998.00000000000000aa." + ns + "." + host));
  efference::write_file_atomic(target, "done");
  EXPECT_FALSE(fs::exists(gone));
  EXPECT_FALSE(fs::exists(t.path / ("d.h5.tmp.999999998.00000000000000aa." + ns + "." + host)));
  for (const fs::path& p : {other_host, other_ns, alive, old_form}) EXPECT_TRUE(fs::exists(p)) << p;
}

TEST(AtomicDir, TheRootDirectoryIsRefusedNotWalkedUp) {
  EXPECT_THROW(efference::AtomicDir("/"), efference::UsageError);
  EXPECT_THROW(efference::AtomicDir("/.."), efference::UsageError);
  EXPECT_THROW(efference::AtomicDir(""), efference::UsageError);
}

TEST(OutputDir, OutputPathsThatWouldDeleteTheirInputAreRefused) {
  efference::testing::TempDir t("efference-core", "outpath");
  const fs::path in = t.path / "in" / "metrics.csv";
  fs::create_directories(in.parent_path());
  std::ofstream(in) << "x";
  using efference::check_output_path;
  EXPECT_THROW(check_output_path("", {in}), efference::UsageError);
  EXPECT_THROW(check_output_path("/", {in}), efference::UsageError);
  EXPECT_THROW(check_output_path(t.path / "in", {in}), efference::UsageError);
  EXPECT_THROW(check_output_path(t.path / "in" / ".." / "in" / "", {in}), efference::UsageError);
  EXPECT_THROW(check_output_path(in, {in}), efference::UsageError);
  fs::create_symlink(t.path / "in", t.path / "alias");
  EXPECT_THROW(check_output_path(t.path / "alias", {in}), efference::UsageError);
  EXPECT_NO_THROW(check_output_path(t.path / "in" / "out", {in, t.path / "in"}));
  EXPECT_NO_THROW(check_output_path(t.path / "other", {in}));
}

TEST(OutputDir, ALockThatIsALinkIsRefusedAndItsTargetUntouched) {
  efference::testing::TempDir t("efference-core", "lock-link");
  const fs::path out = t.path / "out", victim = t.path / "victim";
  fs::create_directories(out);
  std::ofstream(victim) << "secret";
  fs::create_symlink(victim, out / ".lock");
  EXPECT_THROW(efference::OutputLock(out, efference::OutputLock::Mode::Exclusive, "test"),
               efference::IoError);
  fs::remove(out / ".lock");
  fs::create_hard_link(victim, out / ".lock");
  EXPECT_THROW(efference::OutputLock(out, efference::OutputLock::Mode::Exclusive, "test"),
               efference::IoError);
  EXPECT_EQ(efference::testing::slurp(victim), "secret");
  fs::remove(out / ".lock");
  EXPECT_NO_THROW(efference::OutputLock(out, efference::OutputLock::Mode::Exclusive, "test"));
}

TEST(Error, ResourceExhaustionHasItsOwnCodeAndWords) {
  try {
    efference::throw_system_error("cannot open f.h5", EMFILE);
  } catch (const efference::ResourceError& e) {
    EXPECT_EQ(e.exit_code(), 71);
    EXPECT_NE(std::string(e.what()).find("too many open files"), std::string::npos) << e.what();
  }
  EXPECT_THROW(efference::throw_system_error("x", ENOMEM), efference::ResourceError);
  try {
    efference::throw_system_error("cannot write f", ENOSPC);
  } catch (const efference::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("disk full"), std::string::npos) << e.what();
  }
}

TEST(OutputDir, AFolderOfTheProgramsPlantedAsALinkIsRefused) {
  efference::testing::TempDir t("efference-core", "dir-link");
  const fs::path out = t.path / "out", elsewhere = t.path / "elsewhere";
  fs::create_directories(out);
  fs::create_directories(elsewhere);
  fs::create_directory_symlink(elsewhere, out / "exp1");
  EXPECT_THROW(efference::create_output_dir(out / "exp1" / "run00", 2), efference::IoError);
  EXPECT_TRUE(fs::is_empty(elsewhere));
  // The user's own --out may be a link: only the levels the program names are checked.
  fs::create_directory_symlink(out, t.path / "alias");
  EXPECT_NO_THROW(efference::create_output_dir(t.path / "alias" / "exp2" / "run00", 2));
  EXPECT_TRUE(fs::is_directory(out / "exp2" / "run00"));
}
