#pragma once
// A directory of outputs that appears complete or not at all: files are written into a
// temporary sibling, which commit() swaps with the target in one rename, so a reader or a
// killed job never sees a mixture of an old and a new set of files.
#include <filesystem>

namespace efference {

class AtomicDir {
 public:
  // Creates the temporary sibling "<target>.tmp.<pid>" (the parent must exist; IoError).
  explicit AtomicDir(std::filesystem::path target);
  ~AtomicDir();  // removes the temporary (and, after commit, the replaced old directory)
  AtomicDir(const AtomicDir&) = delete;
  AtomicDir& operator=(const AtomicDir&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  // Exchanges the temporary with an existing target (renameat2 RENAME_EXCHANGE), or
  // renames it when there is none; the old contents are deleted afterwards. A target that
  // exists but is not a directory is an IoError.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
};

}  // namespace efference
