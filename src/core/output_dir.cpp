#include "core/output_dir.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <utility>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "core/atomic_dir.hpp"
#include "core/error.hpp"

namespace efference {
namespace fs = std::filesystem;

void create_output_dir(const fs::path& dir, int own_levels) {
  std::error_code ec;
  fs::path own = dir;
  for (int i = 0; i < own_levels && own.has_relative_path(); ++i, own = own.parent_path()) {
    if (!own.has_filename()) own = own.parent_path();
    if (fs::is_symlink(fs::symlink_status(own, ec)))
      throw IoError("cannot write into " + own.string() +
                    ": it is a symbolic link, which is not followed (remove it; someone else "
                    "may have put it there)");
  }
  if (fs::is_directory(dir, ec)) return;
  // The first component that exists but is not a directory is the clearest culprit.
  for (fs::path p = dir; !p.empty() && p != p.parent_path(); p = p.parent_path())
    if (fs::exists(fs::symlink_status(p, ec)) && !fs::is_directory(p, ec))
      throw IoError("cannot create " + dir.string() + ": " + p.string() +
                    " exists and is not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw_system_error("cannot create " + dir.string(), ec.value());
}

namespace {

// Resolved as far as it exists, so a link or "a/../b" cannot hide that two names are one.
fs::path resolved(const fs::path& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(normal_path(p), ec);
  return ec ? normal_path(p) : normal_path(r);
}

bool is_within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i)
    if (i == inner.end() || *i != *o) return false;
  return true;
}

}  // namespace

void check_output_path(const fs::path& out, const std::vector<fs::path>& inputs,
                       const std::string& option) {
  if (out.empty()) throw UsageError(option + ": expected a directory, got an empty name");
  const fs::path o = resolved(out);
  if (!o.has_relative_path())
    throw UsageError(option + " " + out.string() +
                     ": the root directory cannot be an output directory; name a directory in "
                     "it");
  for (const fs::path& in : inputs) {
    const fs::path i = resolved(in);
    if (i == o)
      throw UsageError(option + " " + out.string() + " is the input " + in.string() +
                       " itself; name another directory for the output");
    if (is_within(i, o))
      throw UsageError(option + " " + out.string() + " contains the input " + in.string() +
                       ", which replacing it would delete; name another directory");
  }
}

void check_replaceable(const fs::path& dir, const std::vector<std::string>& own,
                       const std::string& what) {
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(dir, ec))) return;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const bool ours =
        name == ".lock" || std::any_of(own.begin(), own.end(), [&](const auto& n) {
          return n.back() == '*' ? name.rfind(n.substr(0, n.size() - 1), 0) == 0 : name == n;
        });
    if (!ours)
      throw UsageError(dir.string() + " holds " + name + ", which " + what + " does not write; " +
                       what +
                       " replaces its output directory as a whole, so name a new directory or "
                       "an earlier output of " +
                       what);
  }
  if (ec) throw_system_error("cannot list " + dir.string(), ec.value());
}

OutputLock::OutputLock(fs::path dir, std::string what)
    : dir_(std::move(dir)), what_(std::move(what)) {}

OutputLock::OutputLock(const fs::path& dir, Mode mode, const std::string& what)
    : dir_(dir), what_(what) {
  create_output_dir(dir);
  take(dir / ".lock", mode == Mode::Exclusive);
}

OutputLock OutputLock::existing(const fs::path& dir, const std::string& what) {
  OutputLock l(dir, what);
  std::error_code ec;
  if (fs::is_directory(fs::symlink_status(dir, ec))) l.take(dir / ".lock", true, false);
  return l;
}

OutputLock::OutputLock(OutputLock&& o) noexcept
    : dir_(std::move(o.dir_)), what_(std::move(o.what_)), fds_(std::exchange(o.fds_, {})) {}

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

void OutputLock::take(const fs::path& file, bool exclusive, bool create) {
  const int fd =
      ::open(file.c_str(), O_RDWR | (create ? O_CREAT : 0) | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0 && !create && errno == ENOENT) return;  // no job has locked it
  if (fd < 0) {
    if (errno == ELOOP)
      throw IoError("cannot lock " + file.string() +
                    ": it is a symbolic link, which a lock never follows (remove it; someone "
                    "else may have put it there)");
    throw_system_error("cannot open " + file.string(), errno);
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1) {
    ::close(fd);
    throw IoError("cannot lock " + file.string() +
                  ": it is not a regular file of one link (remove it; someone else may have "
                  "put it there)");
  }
  if (::flock(fd, (exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0) {
    const int err = errno;
    char holder[256] = {};
    const ssize_t n = ::pread(fd, holder, sizeof holder - 1, 0);
    ::close(fd);
    if (err != EWOULDBLOCK) throw_system_error("cannot lock " + file.string(), err);
    // The holder's note, if that process is still there (a shared holder writes none).
    std::string who = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "";
    while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
    const long pid = who.rfind("pid ", 0) == 0 ? std::strtol(who.c_str() + 4, nullptr, 10) : 0;
    if (pid <= 0 || ::kill(static_cast<pid_t>(pid), 0) != 0) who.clear();
    throw UsageError(dir_.string() + " is in use by another efference job" +
                     (who.empty() ? "" : " (" + who + ")") + " (lock " + file.string() +
                     "); wait for it to finish or use another --out");
  }
  if (exclusive && create) {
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
