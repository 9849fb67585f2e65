#include <cstdio>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "generate/preview.hpp"

namespace efference::cli {
namespace {

int run_preview(const Args& args) {
  ArgParser p("efference preview FILE.h5 --out DIR [--first I] [--count K]",
              "Writes one PNG contact sheet per sample: detection image (frame i+1), 32x32\n"
              "image (frame i), flow target as a heat map, and the source mask.");
  p.positional("FILE.h5", "dataset");
  p.option("out", "DIR", "output directory (created if missing)");
  p.option("first", "I", "first sample", "0");
  p.option("count", "K", "number of samples", "4");
  p.option("flow-max", "F", "flow value at the top of the colour map (0 = largest shown)", "0");
  if (!p.parse(args)) return 0;
  if (!p.has("out")) throw UsageError("missing --out DIR (see --help)");
  const double flow_max = p.get_double("flow-max");  // finite, or UsageError
  if (flow_max < 0)
    throw UsageError("--flow-max must be >= 0 (0 = largest shown), got " + p.get("flow-max"));
  const auto files =
      generate::write_preview(p.get("FILE.h5"), p.get("out"), p.get_int("first", 0, 1LL << 40),
                              p.get_int("count", 1, 100000), static_cast<float>(flow_max));
  for (const auto& f : files) std::printf("%s\n", f.c_str());
  return 0;
}

Registrar reg{{"preview", "write PNG contact sheets of dataset samples", run_preview}};

}  // namespace
}  // namespace efference::cli
