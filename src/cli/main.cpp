// efference: the command-line front end. It parses and dispatches; nothing else.
#include <malloc.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

#include "cli/command.hpp"
#include "core/error.hpp"
#include "core/version.hpp"

namespace efference::cli {

namespace {
std::vector<Command>& registry() {
  static std::vector<Command> r;
  return r;
}
}  // namespace

Registrar::Registrar(Command c) { registry().push_back(std::move(c)); }
const std::vector<Command>& commands() { return registry(); }

}  // namespace efference::cli

static void print_help() {
  std::printf(
      "efference %s: a batch experiment engine for a gated multi-modal robot forward model\n\n"
      "usage: efference COMMAND [ARGS...]   (efference COMMAND --help for each)\n\ncommands:\n",
      efference::efference_version().c_str());
  for (const auto& c : efference::cli::commands())
    std::printf("  %-18s %s\n", c.name.c_str(), c.summary.c_str());
}

int main(int argc, char** argv) {
  // Returning memory to the kernel is slow on these VMs; keeping freed memory made
  // Farneback 2x faster.
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_MMAP_THRESHOLD, 64 * 1024 * 1024);

  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_help();
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::printf("efference %s\n", efference::efference_version().c_str());
    return 0;
  }
  const efference::cli::Command* cmd = nullptr;
  std::size_t used = 0;
  for (const auto& c : efference::cli::commands()) {
    if (args.size() >= 2 && c.name == args[0] + " " + args[1]) {
      cmd = &c;
      used = 2;
    }
  }
  if (!cmd)
    for (const auto& c : efference::cli::commands())
      if (c.name == args[0]) {
        cmd = &c;
        used = 1;
      }
  if (!cmd) {
    std::string known;
    for (const auto& c : efference::cli::commands())
      if (c.name.rfind(args[0] + " ", 0) == 0) known += "\n  efference " + c.name;
    if (!known.empty())
      std::fprintf(stderr, "efference: '%s' needs a subcommand:%s\n", args[0].c_str(),
                   known.c_str());
    else
      std::fprintf(stderr, "efference: unknown command '%s' (see efference --help)\n",
                   args[0].c_str());
    return 2;
  }
  try {
    return cmd->run(std::vector<std::string>(args.begin() + static_cast<long>(used), args.end()));
  } catch (const efference::Error& e) {
    std::fprintf(stderr, "efference %s: error: %s\n", cmd->name.c_str(), e.what());
    return e.exit_code();
  } catch (const std::filesystem::filesystem_error& e) {
    // The file system refused, wherever it was asked: an I/O error naming the path (or a
    // resource error: no descriptor or memory left).
    std::string paths = e.path1().string();
    if (!e.path2().empty()) paths += ", " + e.path2().string();
    try {
      efference::throw_system_error(paths, e.code().value());
    } catch (const efference::Error& mapped) {
      std::fprintf(stderr, "efference %s: error: %s\n", cmd->name.c_str(), mapped.what());
      return mapped.exit_code();
    }
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr,
                 "efference %s: error: out of memory (a smaller --samples, fewer --threads, or "
                 "a node with more memory)\n",
                 cmd->name.c_str());
    return efference::ResourceError("").exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "efference %s: internal error: %s\n", cmd->name.c_str(), e.what());
    return 70;
  }
}
