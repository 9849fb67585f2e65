#include "core/output_dir.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/error.hpp"

namespace efference {
namespace fs = std::filesystem;

void create_output_dir(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_directory(dir, ec)) return;
  // The first component that exists but is not a directory is the clearest culprit.
  for (fs::path p = dir; !p.empty() && p != p.parent_path(); p = p.parent_path())
    if (fs::exists(fs::symlink_status(p, ec)) && !fs::is_directory(p, ec))
      throw IoError("cannot create " + dir.string() + ": " + p.string() +
                    " exists and is not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create " + dir.string() + ": " + ec.message());
}

OutputLock::OutputLock(const fs::path& dir, Mode mode, const std::string& what)
    : dir_(dir), what_(what) {
  create_output_dir(dir);
  take(dir / ".lock", mode == Mode::Exclusive);
}

OutputLock::OutputLock(const fs::path& dir, const std::vector<int>& slice, const std::string& what)
    : OutputLock(dir, slice.empty() ? Mode::Exclusive : Mode::Shared, what) {
  lock_runs(slice);
}

void OutputLock::lock_runs(const std::vector<int>& runs) {
  for (int r : runs) {
    char name[32];
    std::snprintf(name, sizeof name, ".lock.run%02d", r);
    take(dir_ / name, true);
  }
}

void OutputLock::take(const fs::path& file, bool exclusive) {
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError("cannot open " + file.string() + ": " + std::strerror(errno));
  if (::flock(fd, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0) {
    const int err = errno;
    char holder[256] = {};
    const ssize_t n = ::pread(fd, holder, sizeof holder - 1, 0);
    ::close(fd);
    if (err != EWOULDBLOCK)
      throw IoError("cannot lock " + file.string() + ": " + std::strerror(err));
    // The holder's note, if that process is still there (a shared holder writes none).
    std::string who = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "";
    while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
    const long pid = who.rfind("pid ", 0) == 0 ? std::strtol(who.c_str() + 4, nullptr, 10) : 0;
    if (pid <= 0 || ::kill(static_cast<pid_t>(pid), 0) != 0) who.clear();
    throw UsageError(dir_.string() + " is in use by another efference job" +
                     (who.empty() ? "" : " (" + who + ")") + " (lock " + file.string() +
                     "); wait for it to finish or use another --out");
  }
  if (exclusive) {
    // Who holds it, for the message a refused job prints; advisory only.
    const std::string who = "pid " + std::to_string(::getpid()) + ", " + what_ + "\n";
    if (::ftruncate(fd, 0) == 0) {
      const ssize_t written = ::pwrite(fd, who.data(), who.size(), 0);
      (void)written;  // a holder that cannot be named still holds the lock
    }
  }
  fds_.push_back(fd);
}

OutputLock::~OutputLock() {
  for (int fd : fds_) ::close(fd);
}

}  // namespace efference
