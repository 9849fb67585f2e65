// efference sequence CHECKPOINT DATA.h5 --out DIR: the paper's Figs. 5 and 6 for one run.
#include <cstdio>
#include <string>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "report/sequence.hpp"

namespace efference::cli {
namespace {

int run_sequence(const Args& args) {
  ArgParser p(
      "efference sequence CHECKPOINT DATA.h5 --out DIR [--kind enter|leave] [--frames N]",
      "Figs. 5 and 6 of the paper for one run: predicts every frame of DATA.h5's test part\n"
      "with the checkpoint's model and its learned weights (MIW), picks by the renderer's\n"
      "truth (the input's cells that differ from /background/image, the scene rendered\n"
      "without arm and balls: on DS1, the arm in view) the clearest window of N frames of\n"
      "one episode in which the hand enters the view, and one in which it leaves, and\n"
      "draws the paper's five rows per frame: the observed image v(t+1), the observed flow,\n"
      "the MIW per modality, the predicted flow and the attenuated image. Writes\n"
      "DIR/enter.{pdf,svg,png} and DIR/leave.* (analysis/figures.py, Debian's\n"
      "python3-matplotlib), their frames' values as DIR/enter.csv and DIR/leave.csv, and\n"
      "DIR/frames.csv: the arm's share (in view; moving, /samples/source) and the weights\n"
      "of every test frame (read by\n"
      "`efference compare` for the Figs. 5/6 finding).");
  p.positional("CHECKPOINT", "a run's checkpoint.bin (OUT/exp<E>/run<RR>/checkpoint.bin)");
  p.positional("DATA.h5", "the dataset the run was tested on (its last 5% is the test part)");
  p.option("out", "DIR", "output directory (created; these files in it replaced)");
  p.option("kind", "K", "enter, leave or both", "both");
  p.option("frames", "N", "frames per sequence", "8");
  p.option("scaling", "S", "limits or as-coded: the inputs' scaling (the job's train.scaling)",
           "limits");
  p.threshold_option();
  p.option("python", "PATH", "interpreter for the figure script (sees python3-matplotlib)",
           "/usr/bin/python3");
  p.flag("no-figures", "write the CSV files only");
  if (!p.parse(args)) return 0;
  if (!p.has("out")) throw UsageError("missing --out DIR (see --help)");
  report::SequenceOptions o;
  o.frames = static_cast<int>(p.get_int("frames", 2, 64));
  const std::string kind = p.get("kind");
  if (kind == "enter")
    o.kinds = {report::Crossing::Enter};
  else if (kind == "leave")
    o.kinds = {report::Crossing::Leave};
  else if (kind != "both")
    throw UsageError("--kind: expected enter, leave or both, got '" + kind + "'");
  o.scaling = p.get("scaling");
  if (o.scaling != "limits" && o.scaling != "as-coded")
    throw UsageError("--scaling: expected limits or as-coded, got '" + o.scaling + "'");
  o.threshold = p.threshold(o.threshold);
  o.python = p.get("python");
  o.figures = !p.flag_set("no-figures");
  const report::SequenceOutcome r =
      report::write_sequences(p.get("CHECKPOINT"), p.get("DATA.h5"), p.get("out"), o);
  for (const auto& [c, w] : r.windows)
    std::printf("%s: test frames %lld-%lld (score %.3f)\n", report::to_string(c),
                static_cast<long long>(w.first), static_cast<long long>(w.first + w.frames - 1),
                w.score);
  if (!r.figures_note.empty())
    std::fprintf(stderr, "efference sequence: %s\n", r.figures_note.c_str());
  for (const auto& f : r.written) std::printf("%s\n", f.c_str());
  return 0;
}

Registrar reg{{"sequence",
               "the MIW frame by frame as the hand enters and leaves the view (Figs. 5, 6)",
               run_sequence}};

}  // namespace
}  // namespace efference::cli
