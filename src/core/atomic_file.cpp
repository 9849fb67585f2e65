#include "core/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace efference {
namespace fs = std::filesystem;

namespace {

// The host's name as it may appear in a file name: letters, digits, '-', '_' and '.'.
std::string this_host() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "localhost";
  std::string h(buf);
  if (h.size() > 64) h.resize(64);
  for (char& c : h)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return h;
}

// The PID namespace's inode ("pid:[4026531836]" -> "4026531836"): two containers on one host
// can both have a process 12 that are different processes.
std::string this_pid_namespace() {
  char buf[64] = {};
  const ssize_t n = ::readlink("/proc/self/ns/pid", buf, sizeof buf - 1);
  std::string digits;
  for (ssize_t i = 0; i < n; ++i)
    if (buf[i] >= '0' && buf[i] <= '9') digits.push_back(buf[i]);
  return digits.empty() ? "0" : digits;
}

std::string random_hex() {
  unsigned char b[8] = {};
  std::size_t got = 0;
  while (got < sizeof b) {
    const ssize_t n = ::getrandom(b + got, sizeof b - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_system_error("cannot draw a random name", errno);
    }
    got += static_cast<std::size_t>(n);
  }
  char out[17] = {};
  for (std::size_t i = 0; i < sizeof b; ++i) std::snprintf(out + 2 * i, 3, "%02x", b[i]);
  return out;
}

bool all_of(const std::string& s, const char* chars) {
  return !s.empty() && s.find_first_not_of(chars) == std::string::npos;
}

fs::path dir_of(const fs::path& target) {
  const fs::path d = target.parent_path();
  return d.empty() ? fs::path(".") : d;
}

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

fs::path temp_name(const fs::path& target) {
  fs::path t = target;
  t += ".tmp." + std::to_string(::getpid()) + "." + random_hex() + "." + this_pid_namespace() +
       "." + this_host();
  return t;
}

int create_new_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    if (err == EEXIST)
      throw IoError("cannot create " + path.string() +
                    ": the name exists (a file or a symbolic link put there by someone else); "
                    "it is left as it is");
    throw_system_error("cannot create " + path.string(), err);
  }
  return fd;
}

void remove_stale_temporaries(const fs::path& target) {
  const fs::path dir = dir_of(target);
  const std::string prefix = target.filename().string() + ".tmp.";
  const std::string host = this_host(), ns = this_pid_namespace();
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    // <pid>.<random>.<namespace>.<host>; the host may hold dots itself.
    const std::string rest = name.substr(prefix.size());
    const std::size_t a = rest.find('.'), b = a == std::string::npos ? a : rest.find('.', a + 1),
                      c = b == std::string::npos ? b : rest.find('.', b + 1);
    if (c == std::string::npos) continue;
    const std::string pid_s = rest.substr(0, a), rand_s = rest.substr(a + 1, b - a - 1),
                      ns_s = rest.substr(b + 1, c - b - 1), host_s = rest.substr(c + 1);
    if (!all_of(pid_s, "0123456789") || pid_s.size() > 9 || !all_of(rand_s, "0123456789abcdef") ||
        ns_s != ns || host_s != host)
      continue;
    const pid_t pid = static_cast<pid_t>(std::stol(pid_s));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    std::error_code rm;
    if (fs::remove_all(it->path(), rm) > 0 && !rm)
      std::fprintf(stderr, "note: removed %s, left by process %d of this host, which is gone\n",
                   it->path().c_str(), static_cast<int>(pid));
  }
}

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)) {
  const fs::path dir = dir_of(target_);
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw IoError("cannot write " + target_.string() + ": directory " + dir.string() +
                  " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw IoError("cannot write " + target_.string() + ": directory " + dir.string() +
                  " is not writable");
  remove_stale_temporaries(target_);
  temp_ = temp_name(target_);
  fd_ = create_new_file(temp_);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(temp_.c_str());
}

std::string AtomicFile::open_name() const {
  std::string proc = "/proc/self/fd/" + std::to_string(fd_);
  struct stat a {
  }, b{};
  // The same file through /proc, or (without /proc) the temporary's own name.
  if (::stat(proc.c_str(), &a) == 0 && ::fstat(fd_, &b) == 0 && a.st_ino == b.st_ino &&
      a.st_dev == b.st_dev)
    return proc;
  return temp_.string();
}

void AtomicFile::write(std::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd_, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_system_error("cannot write " + target_.string(), errno);
    }
    data.remove_prefix(static_cast<std::size_t>(n));
  }
}

void fsync_path(const fs::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) throw_system_error("cannot open " + path.string(), errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw_system_error("fsync failed for " + path.string(), err);
}

void AtomicFile::commit() {
  if (::fsync(fd_) != 0) throw_system_error("fsync failed for " + temp_.string(), errno);
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0) throw_system_error("cannot write " + target_.string(), errno);
  if (::rename(temp_.c_str(), target_.c_str()) != 0)
    throw_system_error("cannot rename " + temp_.string() + " to " + target_.string(), errno);
  committed_ = true;
  fsync_dir(dir_of(target_));
}

void write_file_atomic(const fs::path& target, std::string_view content) {
  AtomicFile f(target);
  f.write(content);
  f.commit();
}

std::string read_file(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw InputError(path.string() + " is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_system_error("cannot read " + path.string(), errno);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace efference
