// AtomicDir: nothing appears until commit; commit replaces an existing directory whole (no
// file of the old one survives) and leaves no temporary; an uncommitted one leaves the old.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include "common/scratch.hpp"
#include "core/atomic_dir.hpp"
#include "core/error.hpp"

namespace efference {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(AtomicDir, AppearsOnCommitAndReplacesTheOldWhole) {
  testing::TempDir t("efference-core", "atomic-dir");
  const fs::path out = t.path / "out";
  {
    AtomicDir d(out);
    std::ofstream(d.temp_path() / "a.txt") << "new";
    EXPECT_FALSE(fs::exists(out));
    d.commit();
  }
  EXPECT_EQ(testing::slurp(out / "a.txt"), "new");
  EXPECT_EQ(entries(t.path), std::vector<std::string>{"out"});
  fs::create_directories(out / "sub");
  std::ofstream(out / "stale.txt") << "old";
  {
    AtomicDir d(out / "");  // a trailing slash names the same directory
    std::ofstream(d.temp_path() / "b.txt") << "newer";
    EXPECT_TRUE(fs::exists(out / "stale.txt"));  // the old stays whole until commit
    d.commit();
  }
  EXPECT_EQ(entries(out), std::vector<std::string>{"b.txt"});
  EXPECT_EQ(entries(t.path), std::vector<std::string>{"out"});
}

TEST(AtomicDir, UncommittedLeavesTheOldAndNoTemporary) {
  testing::TempDir t("efference-core", "atomic-dir-abort");
  const fs::path out = t.path / "out";
  fs::create_directories(out);
  std::ofstream(out / "kept.txt") << "old";
  {
    AtomicDir d(out);
    std::ofstream(d.temp_path() / "half.txt") << "half";
  }
  EXPECT_EQ(entries(out), std::vector<std::string>{"kept.txt"});
  EXPECT_EQ(entries(t.path), std::vector<std::string>{"out"});
}

TEST(AtomicDir, BadTargetsAreIoErrors) {
  testing::TempDir t("efference-core", "atomic-dir-bad");
  EXPECT_THROW(AtomicDir(t.path / "missing" / "out"), IoError);
  std::ofstream(t.path / "file") << "x";
  AtomicDir d(t.path / "file");
  EXPECT_THROW(d.commit(), IoError);
  EXPECT_EQ(testing::slurp(t.path / "file"), "x");
}

}  // namespace
}  // namespace efference
