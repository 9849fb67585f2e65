#pragma once
// An output directory that one job owns: created (an IoError naming the path otherwise) and
// locked with flock on DIR/.lock, so a second job on the same --out is refused while the
// first runs. The lock goes with the process, also when it is killed.
//
// The lock file is opened with O_NOFOLLOW and must be a regular file with one link: a
// symbolic or hard link planted at its name is refused, never written through.
//
// Array tasks train disjoint runs into one directory at once: they take the directory lock
// shared and each run's lock (DIR/.lock.run<RR>) exclusive. A whole job, a merge and an
// analysis take the directory lock exclusive.
#include <filesystem>
#include <string>
#include <vector>

namespace efference {

// Creates `dir` and its parents; IoError "cannot create DIR: <reason>" (a file in the way,
// a read-only file system, no permission). The last `own_levels` components of `dir` are
// folders the program names inside an output directory (a run's "exp1/run00"): one that
// exists as a symbolic link is refused (IoError), so nothing is written through a link
// planted there.
void create_output_dir(const std::filesystem::path& dir, int own_levels = 0);

// Refuses (UsageError, exit 2) an output path `option` ("--out") that is empty, the root
// directory, or that equals or contains one of `inputs` (files or directories the command
// reads): a command that replaces its output would delete what it reads.
void check_output_path(const std::filesystem::path& out,
                       const std::vector<std::filesystem::path>& inputs,
                       const std::string& option = "--out");
// Refuses (UsageError) a directory that a command replaces as a whole if it holds anything
// but `own` (the names the command writes) and .lock: a directory of other files is not an
// earlier output of `what`, and replacing it would delete them. A missing `dir` passes.
void check_replaceable(const std::filesystem::path& dir, const std::vector<std::string>& own,
                       const std::string& what);

class OutputLock {
 public:
  enum class Mode { Exclusive, Shared };
  // Creates the directory and takes DIR/.lock; UsageError naming the holder if another
  // process has it.
  OutputLock(const std::filesystem::path& dir, Mode mode, const std::string& what);
  // Holds DIR/.lock exclusive if it exists, creating neither the directory nor the file
  // (nothing to hold if either is missing: no job has the directory).
  static OutputLock existing(const std::filesystem::path& dir, const std::string& what);
  // A job's lock: the directory exclusive when `slice` is empty (the whole job), else
  // shared, with the exclusive lock of each run of the array task's slice.
  OutputLock(const std::filesystem::path& dir, const std::vector<int>& slice,
             const std::string& what);
  ~OutputLock();
  OutputLock(OutputLock&& o) noexcept;
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  OutputLock& operator=(OutputLock&&) = delete;

 private:
  OutputLock(std::filesystem::path dir, std::string what);
  void lock_runs(const std::vector<int>& runs);
  void take(const std::filesystem::path& file, bool exclusive, bool create = true);
  std::filesystem::path dir_;
  std::string what_;
  std::vector<int> fds_;
};

}  // namespace efference
