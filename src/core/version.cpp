#include "core/version.hpp"

#include <map>
#include <mutex>

#include "efference_git.hpp"
#include "efference_libs.hpp"

namespace efference {
namespace {
std::mutex& mu() {
  static std::mutex m;
  return m;
}
std::map<std::string, std::string>& libs() {
  static std::map<std::string, std::string> m;
  return m;
}
}  // namespace

std::string git_revision() { return EFFERENCE_GIT_REVISION; }
std::string efference_version() { return std::string(EFFERENCE_VERSION) + "+" + git_revision(); }

void register_library_version(const std::string& name, const std::string& version) {
  std::lock_guard lock(mu());
  libs()[name] = version;
}

std::string library_versions() {
  std::lock_guard lock(mu());
  std::string out = "gcc " __VERSION__ "; " EFFERENCE_BUILD_LIBRARIES;
  for (const auto& [k, v] : libs()) out += "; " + k + " " + v;
  return out;
}

}  // namespace efference
