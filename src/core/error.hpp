#pragma once
// One small error hierarchy, thrown only at the edges (config, CLI, HDF5, checkpoints).
// main() maps each kind to an exit code a batch scheduler records.
#include <stdexcept>
#include <string>

namespace efference {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  virtual int exit_code() const { return 1; }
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

// SIGTERM (a cluster pre-empting the task) stopped the job between steps; the outputs are
// those of the last complete epoch, and --resume continues from there.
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
