#pragma once
// Small file systems for the I/O-failure tests: a tmpfs of a given size (a full disk) and a
// read-only bind mount. Mounting needs root; a test that cannot mount skips.
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

namespace efference::testing {

class Mount {
 public:
  // A tmpfs of `size` (e.g. "2m") on `dir`.
  static Mount tmpfs(const std::filesystem::path& dir, const std::string& size) {
    Mount m(dir);
    std::filesystem::create_directories(dir);
    const std::string opts = "size=" + size;
    if (::geteuid() != 0)
      m.why_ = "not root: cannot mount";
    else if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, opts.c_str()) != 0)
      m.why_ = std::string("mount tmpfs: ") + std::strerror(errno);
    else
      m.mounted_ = true;
    return m;
  }
  // `dir` (existing) bound read-only onto itself.
  static Mount read_only(const std::filesystem::path& dir) {
    Mount m(dir);
    if (::geteuid() != 0) {
      m.why_ = "not root: cannot mount";
      return m;
    }
    if (::mount(dir.c_str(), dir.c_str(), nullptr, MS_BIND, nullptr) != 0) {
      m.why_ = std::string("bind mount: ") + std::strerror(errno);
      return m;
    }
    m.mounted_ = true;
    if (::mount(nullptr, dir.c_str(), nullptr, MS_BIND | MS_REMOUNT | MS_RDONLY, nullptr) != 0)
      m.why_ = std::string("read-only remount: ") + std::strerror(errno);
    return m;
  }
  Mount(Mount&& o) noexcept : dir_(o.dir_), why_(o.why_), mounted_(o.mounted_) {
    o.mounted_ = false;
  }
  Mount(const Mount&) = delete;
  Mount& operator=(const Mount&) = delete;
  ~Mount() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  bool ok() const { return mounted_ && why_.empty(); }
  const std::string& why() const { return why_; }

 private:
  explicit Mount(std::filesystem::path dir) : dir_(std::move(dir)) {}
  std::filesystem::path dir_;
  std::string why_;
  bool mounted_ = false;
};

}  // namespace efference::testing
