// `efference evaluate`: saved runs' models on a dataset's test part, with the losses the
// trainer reports after an epoch. Compares test collections on models trained once, e.g. a
// candidate DS2 or DS3 world against DS1 with exp. 1's checkpoints.
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "train/evaluate.hpp"
#include "train/loader.hpp"

namespace efference::cli {
namespace {

int run(const Args& args) {
  ArgParser p(
      "efference evaluate DATA.h5 CHECKPOINT... [--scaling limits|as-coded] [--format json]",
      "Evaluates each checkpoint (a run's checkpoint.bin) on the test part of DATA.h5,\n"
      "dropout off, as the trainer does after an epoch: val_loss and val_main per sample\n"
      "per pixel, and main_masked (share of cells predicted above --threshold). Prints one line\n"
      "per checkpoint and the mean over them.");
  p.positional("data", "dataset file (efference generate); its test part is used");
  p.positional("checkpoint", "checkpoint.bin of a run (several allowed)", true, true);
  p.option("scaling", "S", "limits or as-coded: how the runs scaled their inputs", "limits");
  p.format_option();
  p.threshold_option();
  if (!p.parse(args)) return 0;
  const std::string format = p.format();
  const float threshold = p.threshold(nn::kReferenceMaskThreshold);
  if (p.get("scaling") != "limits" && p.get("scaling") != "as-coded")
    throw UsageError("--scaling: expected limits or as-coded, got '" + p.get("scaling") + "'");
  const train::Scaling scaling = train::parse_scaling(p.get("scaling"));
  train::SampleSet test = train::load_part(p.get("data"), train::Part::Test);
  train::scale_inputs(test, scaling);

  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  double loss = 0, main = 0, masked = 0;
  const std::vector<std::string> paths = p.all("checkpoint");
  for (const std::string& path : paths) {
    train::SavedModel m = train::load_saved_model(path);
    const train::TestLosses t = train::evaluate_model(m.model, test, threshold);
    loss += t.val_loss, main += t.val_main, masked += t.main_masked;
    runs.push_back({{"checkpoint", path},
                    {"variant", m.variant},
                    {"run", m.run},
                    {"epoch", m.epoch},
                    {"val_loss", t.val_loss},
                    {"val_main", t.val_main},
                    {"main_masked", t.main_masked}});
    if (format == "text")
      std::printf("%s  %s run %d epoch %d  val_loss %.6g  val_main %.6g  main_masked %.4f\n",
                  path.c_str(), m.variant.c_str(), m.run, m.epoch, t.val_loss, t.val_main,
                  t.main_masked);
  }
  const double n = static_cast<double>(paths.size());
  if (format == "json") {
    nlohmann::ordered_json j = {
        {"data", p.get("data")},
        {"test_samples", test.count},
        {"scaling", p.get("scaling")},
        {"runs", runs},
        {"mean", {{"val_loss", loss / n}, {"val_main", main / n}, {"main_masked", masked / n}}},
        {"version", efference_version()}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf(
        "mean over %zu on %lld test samples of %s: val_loss %.6g  val_main %.6g  "
        "main_masked %.4f\n",
        paths.size(), static_cast<long long>(test.count), p.get("data").c_str(), loss / n, main / n,
        masked / n);
  }
  return 0;
}

Registrar reg{
    {"evaluate", "saved runs' models on a dataset's test part (val_loss, val_main)", run}};

}  // namespace
}  // namespace efference::cli
