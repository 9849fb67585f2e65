// analysis/figures.py is run as a child process (posix_spawn: no shell, so paths need no
// quoting); its exit status 3 means "matplotlib is missing", by the script's own check.
#include "report/paper_figures.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/error.hpp"

extern char** environ;

namespace efference::report {

FigureRun draw_paper_figures(const std::vector<std::filesystem::path>& metrics,
                             const std::filesystem::path& dir, const std::string& python,
                             const std::filesystem::path& script) {
  std::vector<std::string> args;
  args.reserve(metrics.size());
  for (const auto& m : metrics) args.push_back(m.string());
  return run_figure_script(args, dir, python, script);
}

FigureRun run_figure_script(const std::vector<std::string>& more, const std::filesystem::path& dir,
                            const std::string& python, const std::filesystem::path& script) {
  namespace fs = std::filesystem;
  const fs::path s = script.empty() ? fs::path(EFFERENCE_FIGURES_SCRIPT) : script;
  FigureRun run;
  std::error_code ec;
  if (!fs::is_regular_file(s, ec)) {
    run.note = "figures not drawn: " + s.string() + " not found";
    return run;
  }
  std::vector<std::string> args = {python, s.string(), "--out", dir.string()};
  args.insert(args.end(), more.begin(), more.end());
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0) {
    run.note = "figures not drawn: cannot run " + python + " (" + std::strerror(rc) +
               "); Debian's python3 with python3-matplotlib draws them";
    return run;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw Error("waitpid failed for " + python + ": " + std::strerror(errno));
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 3) {
    run.note = "figures not drawn: matplotlib is not available to " + python +
               " (apt-get install python3-matplotlib, see scripts/install-deps.sh)";
    return run;
  }
  if (code != 0)
    throw Error("figure script failed (" +
                (code < 0 ? std::string("killed by a signal") : "exit " + std::to_string(code)) +
                "): " + python + " " + s.string());
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file(ec)) run.files.push_back(e.path().filename().string());
  std::sort(run.files.begin(), run.files.end());
  return run;
}

}  // namespace efference::report
