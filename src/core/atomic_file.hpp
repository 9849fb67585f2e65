#pragma once
// Outputs are written to a temporary name in the same directory and renamed when complete,
// so a killed job leaves the old file or the new one, never a torn one.
//
// Every file and directory this program creates goes through here or output_dir.hpp:
// - a temporary is created with O_CREAT | O_EXCL | O_NOFOLLOW (mkdir for a directory), so a
//   name planted beforehand, a symbolic link above all, is never opened: its target stays
//   untouched. Its name is unique across hosts and PID namespaces sharing a directory:
//   "<target>.tmp.<pid>.<random>.<pid namespace>.<host>";
// - the final name is given by rename(2), which replaces a link planted there instead of
//   following it;
// - a temporary left by a killed job is removed only if this host and PID namespace made it
//   and its process is gone.
#include <filesystem>
#include <string>
#include <string_view>

namespace efference {

class AtomicFile {
 public:
  // Checks that the target's directory exists and is writable, then creates the temporary
  // (IoError otherwise).
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();  // removes the temporary unless commit() ran
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  // The temporary, opened for writing by the constructor.
  int fd() const { return fd_; }
  // A name that opens exactly the file fd() holds ("/proc/self/fd/N"), for libraries that
  // take a name (HDF5): it cannot be redirected by renaming or linking in the directory.
  std::string open_name() const;
  // Writes all of `data` at the end of the temporary; IoError naming the target.
  void write(std::string_view data);
  // fsync the temporary, rename it onto the target, fsync the directory.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  int fd_ = -1;
  bool committed_ = false;
};

// Whole-file convenience: write `content` atomically.
void write_file_atomic(const std::filesystem::path& target, std::string_view content);
std::string read_file(const std::filesystem::path& path);
// fsync a file that is already closed (used before renames).
void fsync_path(const std::filesystem::path& path);

// A fresh name for a temporary beside `target` (see above); nothing is created.
std::filesystem::path temp_name(const std::filesystem::path& target);
// Creates `path` as a new, empty regular file (O_CREAT | O_EXCL | O_NOFOLLOW, mode 0644) and
// returns its descriptor; an existing name, a symbolic link included, is an IoError.
int create_new_file(const std::filesystem::path& path);
// Removes "<target>.tmp.*" files and directories that this host and PID namespace made and
// whose process is gone, with a note on stderr. Temporaries of other hosts, of other PID
// namespaces and of live processes are left alone.
void remove_stale_temporaries(const std::filesystem::path& target);

}  // namespace efference
