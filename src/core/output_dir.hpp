#pragma once
// An output directory that one job owns: created (an IoError naming the path otherwise) and
// locked with flock on DIR/.lock, so a second job on the same --out is refused while the
// first runs. The lock goes with the process, also when it is killed.
//
// Array tasks train disjoint runs into one directory at once: they take the directory lock
// shared and each run's lock (DIR/.lock.run<RR>) exclusive. A whole job, a merge and an
// analysis take the directory lock exclusive.
#include <filesystem>
#include <string>
#include <vector>

namespace efference {

// Creates `dir` and its parents; IoError "cannot create DIR: <reason>" (a file in the way,
// a read-only file system, no permission).
void create_output_dir(const std::filesystem::path& dir);

class OutputLock {
 public:
  enum class Mode { Exclusive, Shared };
  // Creates the directory and takes DIR/.lock; UsageError naming the holder if another
  // process has it.
  OutputLock(const std::filesystem::path& dir, Mode mode, const std::string& what);
  // A job's lock: the directory exclusive when `slice` is empty (the whole job), else
  // shared, with the exclusive lock of each run of the array task's slice.
  OutputLock(const std::filesystem::path& dir, const std::vector<int>& slice,
             const std::string& what);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  void lock_runs(const std::vector<int>& runs);
  void take(const std::filesystem::path& file, bool exclusive);
  std::filesystem::path dir_;
  std::string what_;
  std::vector<int> fds_;
};

}  // namespace efference
