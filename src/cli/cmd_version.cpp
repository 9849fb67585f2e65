#include <cstdio>

#include "cli/args.hpp"
#include "core/version.hpp"

namespace efference::cli {
namespace {
Registrar reg{
    {"version", "print the version, git revision and library versions", [](const Args& args) {
       ArgParser p("efference version", "Prints what every output file records.");
       if (!p.parse(args)) return 0;
       std::printf("efference %s\n%s\n", efference_version().c_str(), library_versions().c_str());
       return 0;
     }}};
}  // namespace
}  // namespace efference::cli
