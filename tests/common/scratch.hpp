#pragma once
// Shared by the test suites: a scratch directory removed with its contents at scope exit,
// and whole-file reads.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace efference::testing {

struct TempDir {
  std::filesystem::path path;
  TempDir(const std::string& prefix, const std::string& tag) {
    path = std::filesystem::temp_directory_path() /
           (prefix + "-" + tag + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace efference::testing
