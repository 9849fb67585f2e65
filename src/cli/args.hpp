#pragma once
// A small declarative argument parser: options with help text, --help, and UsageError on
// anything unknown, so every subcommand behaves the same.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cli/command.hpp"

namespace efference::cli {

class ArgParser {
 public:
  ArgParser(std::string usage, std::string description);
  // --name VALUE (repeatable collects all values).
  void option(const std::string& name, const std::string& metavar, const std::string& help,
              std::optional<std::string> def = std::nullopt, bool repeatable = false);
  // --name (boolean).
  void flag(const std::string& name, const std::string& help);
  // A positional argument. A variadic one (the last) also takes every further argument.
  void positional(const std::string& name, const std::string& help, bool required = true,
                  bool variadic = false);
  // Returns false if --help was printed (the caller returns 0).
  bool parse(const Args& args);

  bool has(const std::string& name) const;
  std::string get(const std::string& name) const;
  std::vector<std::string> all(const std::string& name) const;
  long long get_int(const std::string& name, long long lo, long long hi) const;
  double get_double(const std::string& name) const;
  // The value if it is one of `allowed`, else UsageError "--NAME: expected a, b or c, got 'X'".
  std::string get_choice(const std::string& name, const std::vector<std::string>& allowed) const;
  // --format FMT, text or json (`def` when absent); read it with format().
  void format_option(const std::string& def = "text");
  std::string format() const { return get_choice("format", {"text", "json"}); }
  // --threshold T, the mask threshold (a job's detect.threshold); read it with threshold().
  void threshold_option();
  // The value in [0, 1e6] as [detect] threshold allows, or `def` when absent.
  float threshold(float def) const;
  bool flag_set(const std::string& name) const { return has(name); }
  std::string help() const;

 private:
  struct Opt {
    std::string metavar, help;
    std::optional<std::string> def;
    bool is_flag = false, repeatable = false;
  };
  struct Pos {
    std::string name, help;
    bool required, variadic;
  };
  std::string usage_, description_;
  std::vector<std::pair<std::string, Opt>> opts_;
  std::vector<Pos> pos_;
  std::map<std::string, std::vector<std::string>> values_;
};

// Common: --threads T (0 = all cores); sets OpenMP and pins OpenCV to one thread.
int apply_threads(const ArgParser& p);
// --cpus LIST (comma-separated CPU numbers, empty = as the system schedules): binds this
// process, its threads and the processes it starts to those CPUs (before apply_threads,
// whose 0 then means all of them). Returns the list.
std::vector<int> apply_cpus(const ArgParser& p);

}  // namespace efference::cli
