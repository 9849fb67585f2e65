#pragma once
// One small error hierarchy, thrown only at the edges (config, CLI, HDF5, checkpoints).
// main() maps each kind to an exit code a batch scheduler records.
#include <sys/resource.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace efference {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  virtual int exit_code() const { return 70; }  // EX_SOFTWARE: a kind nobody named is a bug
};

// Bad command line: unknown flag, missing argument.
class UsageError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 2; }
};

// Bad job file or --set override: names the file, line, key and what was expected.
class ConfigError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 2; }
};

// Bad input data: malformed CSV, dataset with the wrong schema, NaN in a dataset, a
// statistical test whose preconditions fail.
class InputError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 2; }
};

// The file system refused: unwritable path, failed rename, HDF5 write error.
class IoError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 74; }  // EX_IOERR
};

// The machine ran out of a resource the job needs: memory, or file descriptors (ulimit -n).
// Nothing is wrong with the input; the same command may succeed with more of it.
class ResourceError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 71; }  // EX_OSERR
};

// A helper program this one runs failed (compare's figure script: a bad --python, a script
// error, a full disk for its files); its own messages are on stderr above ours.
class ToolError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 69; }  // EX_UNAVAILABLE
};

// The error for a system call that failed with `err` while doing `what` ("cannot open F"):
// running out of file descriptors or memory is a ResourceError that says so, a full disk an
// IoError that says so, anything else an IoError with the system's own words.
[[noreturn]] inline void throw_system_error(const std::string& what, int err) {
  if (err == EMFILE || err == ENFILE) {
    rlimit r{};
    std::string limit;
    if (err == EMFILE && ::getrlimit(RLIMIT_NOFILE, &r) == 0)
      limit = " (this process may hold " + std::to_string(r.rlim_cur) + ", ulimit -n)";
    throw ResourceError(what + ": too many open files" + limit +
                        (err == ENFILE ? " in the whole system" : ""));
  }
  if (err == ENOMEM) throw ResourceError(what + ": out of memory");
  if (err == ENOSPC || err == EDQUOT)
    throw IoError(what + ": no space left on the device (disk full or over quota)");
  throw IoError(what + ": " + std::strerror(err));
}

// SIGTERM, SIGINT or SIGHUP (a cluster pre-empting the task, Ctrl-C, a closed terminal)
// stopped the job between steps; its temporaries are removed and its outputs are those of
// the last complete step (for train and run, the last complete epoch: --resume continues).
class Interrupted : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 75; }  // EX_TEMPFAIL: try again
};

// The physics simulation diverged (a joint angle became non-finite). Neither the input nor
// the program is at fault in a way the other codes name, and a scheduler that sees it can
// tell a numerically unstable scenario from a bad job file.
class PhysicsError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 3; }
};

}  // namespace efference
