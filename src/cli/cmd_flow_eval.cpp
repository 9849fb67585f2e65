// `efference flow-eval FILE.h5`: parses; the evaluation is src/floweval.
#include <chrono>
#include <cstdio>
#include <string>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "floweval/flow_eval.hpp"

namespace efference::cli {
namespace {

int run(const Args& args) {
  ArgParser p(
      "efference flow-eval FILE.h5 [--format json] [--samples N]",
      "Compares the optical-flow estimators with the simulator's true motion on the file's\n"
      "test part (all of a test-only file). The file must hold /samples/flow_true (generate\n"
      "it with --set dataset.flow_true=true). Estimators: the stored target /samples/flow,\n"
      "Farneback recomputed with the file's [flow] settings, and the variational flow\n"
      "(Horn-Schunck on CHOLMOD) computed from the stored 32x32 images. Per source of the\n"
      "motion (/samples/source: static, arm, ball; and all), over valid cells only: end-point\n"
      "error (EPE) and magnitude error in pixels of the 32x32 image, and the IoU of the\n"
      "binarised magnitude (magnitude / flow_scale > --threshold, the attenuation's) with\n"
      "the binarised truth. Also the border artifact: each frame against itself (true motion\n"
      "0), mean magnitude per edge row and column against the interior. One thread; the\n"
      "output is deterministic.");
  p.positional("FILE.h5", "dataset with /samples/flow_true");
  p.format_option();
  p.threshold_option();
  p.option("samples", "N", "only the first N samples of the test part");
  p.flag("quiet", "no timing line on stderr");
  if (!p.parse(args)) return 0;
  const std::string format = p.format();
  floweval::Options opt;
  opt.threshold = p.threshold(opt.threshold);
  if (p.has("samples")) opt.max_samples = p.get_int("samples", 1, 100'000'000);
  const auto t0 = std::chrono::steady_clock::now();
  const floweval::Report r = floweval::evaluate(p.get("FILE.h5"), opt);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (format == "json")
    std::printf("%s\n", floweval::to_json(r).dump(2).c_str());
  else
    std::printf("%s", floweval::to_text(r).c_str());
  if (!p.flag_set("quiet"))
    std::fprintf(stderr, "flow-eval: %lld samples in %.1f s\n", static_cast<long long>(r.samples),
                 s);
  return 0;
}

Registrar reg{{"flow-eval", "optical-flow estimators against the true motion of a dataset", run}};

}  // namespace
}  // namespace efference::cli
