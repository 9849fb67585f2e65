#pragma once
// A directory of outputs that appears complete or not at all: files are written into a
// temporary sibling, which commit() swaps with the target in one rename, so a reader or a
// killed job (SIGKILL included) never sees a mixture of an old and a new set of files.
#include <filesystem>

namespace efference {

class AtomicDir {
 public:
  // Creates the temporary sibling (mkdir, which never follows a link planted at its name;
  // atomic_file.hpp names it), after removing the stale ones of gone processes of this host.
  // The parent must exist (IoError); the root directory is refused (UsageError).
  explicit AtomicDir(const std::filesystem::path& target);
  ~AtomicDir();  // removes the temporary (and, after commit, the replaced old directory)
  AtomicDir(const AtomicDir&) = delete;
  AtomicDir& operator=(const AtomicDir&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  // Exchanges the temporary with an existing target (renameat2 RENAME_EXCHANGE), or
  // renames it when there is none; the old contents are deleted afterwards. A target that
  // exists but is not a directory (a symbolic link included) is an IoError.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
};

// `p` made absolute and normal, without a trailing separator ("out/" and "./out" name
// "/cwd/out"); "/" stays "/".
std::filesystem::path normal_path(const std::filesystem::path& p);

}  // namespace efference
