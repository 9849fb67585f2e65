// `efference bench flow`: the options of floweval/bench.hpp, and its output.
#include <cstdio>
#include <string>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "floweval/bench.hpp"

namespace efference::cli {
namespace {

int run(const Args& args) {
  ArgParser p("efference bench flow [--seconds S] [--format json]",
              "Times Farneback (the dataset's parameters) and the variational estimator on one\n"
              "thread at 32x32 and 320x240, on a synthetic texture shifted by (0.6, -0.4) px at\n"
              "32x32 (scaled with the image). frames_per_s excludes each estimator's first\n"
              "frame (reported apart: the variational solver orders each level's system\n"
              "once per size); magnitude_error is the mean |estimated - true| flow magnitude\n"
              "in pixels away from the border.");
  p.option("seconds", "S", "minimum timed seconds per estimator and size", "2");
  p.format_option();
  if (!p.parse(args)) return 0;
  const double min_s = p.get_double("seconds");
  if (!(min_s >= 0) || min_s > 3600) throw UsageError("--seconds: expected 0..3600");
  const std::string format = p.format();

  const auto rows = floweval::bench_flow(min_s);
  std::fputs((format == "json" ? floweval::flow_bench_json(rows) : floweval::flow_bench_text(rows))
                 .c_str(),
             stdout);
  return 0;
}

Registrar reg{{"bench flow", "time Farneback and the variational flow (frames/s)", run}};

}  // namespace
}  // namespace efference::cli
