#pragma once
// Outputs are written to a temporary name in the same directory and renamed when complete,
// so a killed job leaves the old file or the new one, never a torn one.
#include <filesystem>
#include <string>
#include <string_view>

namespace efference {

class AtomicFile {
 public:
  // Checks that the target's directory exists and is writable (IoError otherwise).
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();  // removes the temporary unless commit() ran
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  // fsync the temporary, rename it onto the target, fsync the directory.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

// Whole-file convenience: write `content` atomically.
void write_file_atomic(const std::filesystem::path& target, std::string_view content);
std::string read_file(const std::filesystem::path& path);
// fsync a file that is already closed (used before renames).
void fsync_path(const std::filesystem::path& path);

}  // namespace efference
