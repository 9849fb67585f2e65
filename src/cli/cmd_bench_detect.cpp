// `efference bench detect`: throughput of the per-epoch detection measure on a dataset's
// test part: raw detection (done once per job), then one measure() with a fresh model (whose
// output is alive, so most images are attenuated and detected again).
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "attenuate/epoch_detector.hpp"
#include "cli/args.hpp"
#include "core/error.hpp"
#include "train/loader.hpp"

namespace efference::cli {
namespace {

int run(const Args& args) {
  ArgParser p("efference bench detect DATA.h5 [--threads T] [--format json]",
              "Times marker detection on the test part of DATA.h5: the raw images, then\n"
              "attenuation + detection for MIW and WS0..WS5 with a fresh model.");
  p.positional("DATA.h5", "dataset file (its last 5% is the test part)");
  p.option("threads", "T", "OpenMP threads (0 = all cores)", "1");
  p.option("format", "FMT", "text or json", "text");
  if (!p.parse(args)) return 0;
  const int threads = apply_threads(p);
  const std::string format = p.get("format");
  if (format != "text" && format != "json")
    throw UsageError("--format: expected text or json, got '" + format + "'");
  const std::filesystem::path data = p.get("DATA.h5");
  const attenuate::DetectionImages images = attenuate::load_detection_images(data);
  train::SampleSet test = train::load_part(data, train::Part::Test);
  train::scale_inputs(test, train::Scaling::Limits);
  nn::Model model(nn::ModelOptions::paper(), 1);

  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const attenuate::EpochDetector det(images, attenuate::paper_conditions());
  const double raw_s = std::chrono::duration<double>(clock::now() - t0).count();
  const auto t1 = clock::now();
  const attenuate::EpochDetection d = det.measure(model, test);
  const double epoch_s = std::chrono::duration<double>(clock::now() - t1).count();
  std::int64_t edited = 0;
  for (auto e : d.edited) edited += e;
  const double n = static_cast<double>(images.count);
  if (format == "json") {
    const nlohmann::ordered_json j = {
        {"bench", "detect"},
        {"threads", threads},
        {"images", images.count},
        {"width", images.width},
        {"height", images.height},
        {"raw_seconds", raw_s},
        {"raw_images_per_s", n / raw_s},
        {"epoch_seconds", epoch_s},
        {"edited_images", edited},
        {"edited_images_per_s", static_cast<double>(edited) / epoch_s}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf(
        "bench detect: %lld test images (%dx%d) on %d thread(s): raw %.1f images/s; one "
        "epoch's measure %.2f s (%lld attenuated images, %.1f images/s)\n",
        static_cast<long long>(images.count), images.width, images.height, threads, n / raw_s,
        epoch_s, static_cast<long long>(edited), static_cast<double>(edited) / epoch_s);
  }
  return 0;
}

Registrar reg{{"bench detect", "time attenuation + marker detection on a test set", run}};

}  // namespace
}  // namespace efference::cli
