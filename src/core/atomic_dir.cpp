#include "core/atomic_dir.hpp"

#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace efference {
namespace fs = std::filesystem;

namespace {

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

fs::path normal_path(const fs::path& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  if (ec) a = p;
  a = a.lexically_normal();
  // "dir/" normalises to "dir/" (an empty last element); the root keeps its separator.
  if (!a.has_filename() && a.has_relative_path()) a = a.parent_path();
  return a;
}

AtomicDir::AtomicDir(const fs::path& target) {
  if (target.empty()) throw UsageError("cannot write an output directory with an empty name");
  target_ = normal_path(target);
  if (!target_.has_relative_path())
    throw UsageError("cannot replace " + target_.string() +
                     ", the root directory, with an output directory; name a directory in it");
  const fs::path dir = target_.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw IoError("cannot write " + target_.string() + ": directory " + dir.string() +
                  " does not exist");
  remove_stale_temporaries(target_);
  temp_ = temp_name(target_);
  if (::mkdir(temp_.c_str(), 0755) != 0) {
    const int err = errno;
    temp_.clear();  // not ours: the destructor leaves it
    throw_system_error("cannot create a directory beside " + target_.string(), err);
  }
}

AtomicDir::~AtomicDir() {
  if (temp_.empty()) return;
  std::error_code ec;
  fs::remove_all(temp_, ec);
}

void AtomicDir::commit() {
  // The files inside were fsynced by write_file_atomic; the directory entries need it too.
  fsync_dir(temp_);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(target_, ec);
  const bool exists = fs::exists(st);
  if (exists && !fs::is_directory(st))
    throw IoError("cannot replace " + target_.string() + ": it exists and is not a directory" +
                  (fs::is_symlink(st) ? " (a symbolic link, which is not followed)" : ""));
  int rc = exists ? ::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE)
                  : ::rename(temp_.c_str(), target_.c_str());
  if (rc != 0 && exists && (errno == EINVAL || errno == ENOSYS)) {
    // A file system without the exchange: move the old one aside first, which leaves a
    // moment without a target but never a mixed one.
    const fs::path old = temp_name(target_);
    rc = ::rename(target_.c_str(), old.c_str());
    if (rc == 0) rc = ::rename(temp_.c_str(), target_.c_str());
    if (rc == 0) {
      temp_ = old;  // removed by the destructor
    } else {
      const int e = errno;
      ::rename(old.c_str(), target_.c_str());
      errno = e;
    }
  }
  if (rc != 0)
    throw_system_error("cannot move " + temp_.string() + " to " + target_.string(), errno);
  fsync_dir(target_.parent_path());
  // temp_ now names the old target (or nothing); the destructor removes it.
}

}  // namespace efference
