#include "core/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"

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
