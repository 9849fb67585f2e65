// generate on a full file system (issue 13, item 1): HDF5 cannot close a file whose flush
// failed, and its cleanup at exit crashed on it (exit 139 after the message). Whatever
// point the disk fills at, the run exits 74 naming the file and leaves nothing behind.
#include <gtest/gtest.h>

#include <string>

#include "common/mounts.hpp"
#include "common/run_cli.hpp"
#include "common/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using efference::testing::Mount;
using efference::testing::run_cli;

TEST(GenerateFullDisk, ExitsSeventyFourAndLeavesNothing) {
  efference::testing::TempDir dir("efference-full", "generate");
  const fs::path t = dir.path / "t";
  int failed = 0;
  // 400 samples take about 3.3 MB: the disk fills in a sample write (1m, 2m), in the
  // final flush (3200k), or not at all (the file must then be complete).
  for (const char* size : {"1m", "2m", "3200k", "8m"}) {
    Mount m = Mount::tmpfs(t, size);
    if (!m.ok()) GTEST_SKIP() << m.why();
    const auto r =
        run_cli("generate " + std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds1.toml --out " +
                    (t / "x.h5").string() + " --samples 400 --threads 2 --quiet",
                dir.path);
    int files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(t)) ++files;
    if (r.code == 0) {
      EXPECT_EQ(files, 1) << size;
      EXPECT_TRUE(fs::exists(t / "x.h5")) << size;
      continue;
    }
    ++failed;
    EXPECT_EQ(r.code, 74) << size << ": " << r.err;
    EXPECT_NE(r.err.find((t / "x.h5").string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("disk full"), std::string::npos) << r.err;
    EXPECT_EQ(files, 0) << size << ": a temporary was left";
  }
  EXPECT_GE(failed, 2);
}

}  // namespace
