#include "core/atomic_dir.hpp"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace efference {
namespace fs = std::filesystem;

namespace {

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

fs::path parent_of(const fs::path& p) {
  const fs::path d = p.parent_path();
  return d.empty() ? fs::path(".") : d;
}

}  // namespace

AtomicDir::AtomicDir(fs::path target) : target_(std::move(target)) {
  while (!target_.empty() && !target_.has_filename()) target_ = target_.parent_path();
  if (target_.empty()) throw IoError("cannot write an output directory with an empty name");
  const fs::path dir = parent_of(target_);
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw IoError("cannot write " + target_.string() + ": directory " + dir.string() +
                  " does not exist");
  temp_ = target_;
  temp_ += ".tmp." + std::to_string(::getpid());
  fs::remove_all(temp_, ec);  // left by a killed run with the same pid
  if (!fs::create_directory(temp_, ec) || ec)
    throw IoError("cannot create " + temp_.string() + ": " + ec.message());
}

AtomicDir::~AtomicDir() {
  std::error_code ec;
  fs::remove_all(temp_, ec);
}

void AtomicDir::commit() {
  // The files inside were fsynced by write_file_atomic; the directory entries need it too.
  fsync_dir(temp_);
  std::error_code ec;
  const bool exists = fs::exists(fs::symlink_status(target_, ec));
  if (exists && !fs::is_directory(fs::symlink_status(target_, ec)))
    throw IoError("cannot replace " + target_.string() + ": it exists and is not a directory");
  int rc = exists ? ::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE)
                  : ::rename(temp_.c_str(), target_.c_str());
  if (rc != 0 && exists && (errno == EINVAL || errno == ENOSYS)) {
    // A file system without the exchange: move the old one aside first, which leaves a
    // moment without a target but never a mixed one.
    fs::path old = target_;
    old += ".old." + std::to_string(::getpid());
    fs::remove_all(old, ec);
    rc = ::rename(target_.c_str(), old.c_str());
    if (rc == 0) rc = ::rename(temp_.c_str(), target_.c_str());
    if (rc == 0) {
      fs::remove_all(old, ec);
    } else {
      const int e = errno;
      ::rename(old.c_str(), target_.c_str());
      errno = e;
    }
  }
  if (rc != 0)
    throw IoError("cannot move " + temp_.string() + " to " + target_.string() + ": " +
                  std::strerror(errno));
  fsync_dir(parent_of(target_));
  // temp_ now names the old target (or nothing); the destructor removes it.
}

}  // namespace efference
