#pragma once
// Runs the efference binary (EFFERENCE_BINARY, set by efference_add_test) as a user would,
// for the command-line tests: exit code and stderr (run_cli), or stdout too (run_cli_output).
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "common/scratch.hpp"

namespace efference::testing {

struct CliResult {
  int code;  // exit status, -1 if killed by a signal
  std::string err;
};

// `dir` holds the captured stderr for the moment of the call.
inline CliResult run_cli(const std::string& args, const std::filesystem::path& dir) {
  const std::filesystem::path e = dir / "stderr.txt";
  const std::string cmd =
      std::string(EFFERENCE_BINARY) + " " + args + " > /dev/null 2> " + e.string();
  const int rc = std::system(cmd.c_str());
  CliResult r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(e)};
  std::filesystem::remove(e);
  return r;
}

struct CliOutput {
  int code;  // exit status, -1 if killed by a signal
  std::string out, err;
};

// As run_cli, with stdout captured too.
inline CliOutput run_cli_output(const std::string& args, const std::filesystem::path& dir) {
  const std::filesystem::path o = dir / "stdout.txt", e = dir / "stderr.txt";
  const std::string cmd =
      std::string(EFFERENCE_BINARY) + " " + args + " > " + o.string() + " 2> " + e.string();
  const int rc = std::system(cmd.c_str());
  CliOutput r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(o), slurp(e)};
  std::filesystem::remove(o);
  std::filesystem::remove(e);
  return r;
}

}  // namespace efference::testing
