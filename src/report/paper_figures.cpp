// analysis/figures.py is run as a child process (fork and exec: no shell, so paths need no
// quoting); its exit status 3 means "matplotlib is missing", by the script's own check.
#include "report/paper_figures.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/error.hpp"
#include "core/stop.hpp"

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
  // fork and exec rather than posix_spawn: the child asks to be sent SIGTERM when this
  // process dies (SIGKILL included), so it never outlives us. A pipe closed on exec tells
  // the parent why exec failed.
  int pipe_fd[2] = {-1, -1};
  if (::pipe2(pipe_fd, O_CLOEXEC) != 0) throw_system_error("cannot run " + python, errno);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(pipe_fd[0]);
    ::close(pipe_fd[1]);
    throw_system_error("cannot run " + python, err);
  }
  if (pid == 0) {
    ::close(pipe_fd[0]);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the parent died before the line above
    ::execv(python.c_str(), argv.data());
    const int err = errno;
    const ssize_t w = ::write(pipe_fd[1], &err, sizeof err);
    (void)w;
    ::_exit(127);
  }
  ::close(pipe_fd[1]);
  int exec_err = 0;
  ssize_t got = 0;
  do got = ::read(pipe_fd[0], &exec_err, sizeof exec_err);
  while (got < 0 && errno == EINTR && !stop_requested());
  ::close(pipe_fd[0]);
  int status = 0;
  bool stopped = false;
  for (;;) {
    if (stop_requested() && !stopped) {
      ::kill(pid, SIGTERM);  // the child goes with us
      stopped = true;
    }
    if (::waitpid(pid, &status, 0) == pid) break;
    if (errno != EINTR) throw_system_error("cannot wait for " + python, errno);
  }
  throw_if_stop_requested("compare: the figure script",
                          "its temporaries are removed and the earlier output kept");
  if (got == static_cast<ssize_t>(sizeof exec_err)) {
    run.note = "figures not drawn: cannot run " + python + " (" + std::strerror(exec_err) +
               "); Debian's python3 with python3-matplotlib draws them";
    return run;
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 3) {
    run.note = "figures not drawn: matplotlib is not available to " + python +
               " (apt-get install python3-matplotlib, see scripts/install-deps.sh)";
    return run;
  }
  if (code != 0)
    throw ToolError("the figure script failed (" +
                    (code < 0 ? "killed by signal " + std::to_string(WTERMSIG(status))
                              : "exit " + std::to_string(code)) +
                    "; its messages are above): " + python + " " + s.string() +
                    "; --no-figures writes the tables without it");
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file(ec)) run.files.push_back(e.path().filename().string());
  std::sort(run.files.begin(), run.files.end());
  return run;
}

}  // namespace efference::report
