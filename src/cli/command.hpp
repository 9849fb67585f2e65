#pragma once
// Subcommands register themselves from their own cmd_*.cpp file (compiled into the
// executable, so static registration is not dropped by the linker). The CLI only parses
// arguments and dispatches; the work lives in the module libraries.
#include <functional>
#include <string>
#include <vector>

namespace efference::cli {

using Args = std::vector<std::string>;

struct Command {
  std::string name;                     // "generate", or "bench generate" for a two-word command
  std::string summary;                  // one line for `efference --help`
  std::function<int(const Args&)> run;  // gets the arguments after the name
};

struct Registrar {
  explicit Registrar(Command c);
};

const std::vector<Command>& commands();

}  // namespace efference::cli
