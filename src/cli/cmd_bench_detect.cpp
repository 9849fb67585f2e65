// `efference bench detect`: the options of attenuate/bench.hpp, and its output.
#include <cstdio>
#include <string>

#include "attenuate/bench.hpp"
#include "cli/args.hpp"
#include "core/error.hpp"

namespace efference::cli {
namespace {

attenuate::DetectBenchOptions read_options(const ArgParser& p) {
  attenuate::DetectBenchOptions o;
  o.data = p.get("DATA.h5");
  if (p.has("model")) o.model = p.get("model");
  o.variant = p.get_choice("variant", {"paper", "as-coded"});
  o.scaling = train::parse_scaling(p.get_choice("scaling", {"limits", "as-coded"}));
  o.output = p.get_choice("output", {"leaky", "relu"}) == "leaky" ? nn::OutputActivation::Leaky
                                                                  : nn::OutputActivation::Relu;
  o.train_seed = static_cast<std::uint64_t>(p.get_int("train-seed", 0, 1LL << 62));
  o.train_epochs = static_cast<int>(p.get_int("train-epochs", 1, 100000));
  char rest = 0;
  if (std::sscanf(p.get("alive").c_str(), "%lf:%lf%c", &o.alive_lo, &o.alive_hi, &rest) != 2 ||
      !(o.alive_lo <= o.alive_hi))
    throw UsageError("--alive: expected LO:HI with LO <= HI, got '" + p.get("alive") + "'");
  o.soft = p.flag_set("soft");
  o.threshold = p.threshold(o.threshold);
  return o;
}

int run(const Args& args) {
  ArgParser p(
      "efference bench detect DATA.h5 [--model CKPT] [--threads T] [--format json]",
      "Times the per-epoch detection measure on the test part of DATA.h5 under MIW and\n"
      "WS0..WS5, both paths with the masks of one live model: whole-image detection of every\n"
      "attenuated image, then the board-crop shortcut. Prints the speed-up (whole / board\n"
      "crops), the share of per-image counts that agree, and how much the masks change.\n"
      "Without --model it first trains a model on DATA.h5 until its output is alive.");
  p.positional("DATA.h5", "dataset file (its last 5% is the test part)");
  p.option("model", "CKPT", "a run's checkpoint.bin to predict with (no training)");
  p.option("variant", "V", "paper or as-coded: the model trained without --model", "as-coded");
  p.option("scaling", "S", "limits or as-coded: the inputs' scaling", "limits");
  p.option("output", "A", "leaky or relu: the output activation in training (as the jobs' output)",
           "leaky");
  p.option("train-seed", "S", "run seed of the model trained without --model", "3");
  p.option("train-epochs", "E", "at most this many epochs of training", "40");
  // A revived output starts on a few percent of the pixels, with masks that seldom reach a
  // board, and may overshoot to all of them, masking whole frames; learned DS1 runs predict
  // flow on 10-35% of them.
  p.option("alive", "LO:HI", "training stops once the share of test pixels above zero is in LO..HI",
           "0.1:0.5");
  p.threshold_option();
  p.option("threads", "T", "OpenMP threads (0 = all cores)", "1");
  p.format_option();
  p.flag("soft", "also soft_poisson and soft_weighted (scale 0.01), with their solves");
  if (!p.parse(args)) return 0;
  const int threads = apply_threads(p);
  const std::string format = p.format();
  const attenuate::DetectBenchOptions o = read_options(p);
  const attenuate::DetectBench b = attenuate::bench_detect(o, threads);
  std::fputs(attenuate::bench_warnings(b, o).c_str(), stderr);
  std::fputs((format == "json" ? attenuate::to_json(b) : attenuate::to_text(b)).c_str(), stdout);
  return 0;
}

Registrar reg{{"bench detect", "time attenuation + marker detection on a test set", run}};

}  // namespace
}  // namespace efference::cli
