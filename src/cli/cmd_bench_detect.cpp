// `efference bench detect`: the per-epoch detection measure on a dataset's test part, both
// paths in one invocation with the masks of one live model: whole-image detection of every
// attenuated image (the reference) and the board-crop path (attenuate/epoch_detector.hpp).
// It reports the speed-up, the agreement of the per-image counts, and how much the masks
// change, since a model whose output is dead masks nothing and makes any path look fast.
// With --soft the soft conditions are timed and compared too, with their Poisson solves.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#include "attenuate/epoch_detector.hpp"
#include "cli/args.hpp"
#include "core/error.hpp"
#include "train/checkpoint.hpp"
#include "train/loader.hpp"
#include "train/trainer.hpp"

namespace efference::cli {
namespace {

using clock = std::chrono::steady_clock;

double since(clock::time_point t) {
  return std::chrono::duration<double>(clock::now() - t).count();
}

struct LiveModel {
  nn::Model model{nn::ModelOptions::paper(), 1};
  std::string source, variant;
  int epochs = 0;          // trained (a checkpoint's: of its last phase)
  double main_active = 0;  // share of test pixels predicted above zero
};

double main_active(nn::Model& model, const train::SampleSet& test) {
  train::BatchBuffer buf(256);
  std::int64_t active = 0;
  for (std::int64_t f = 0; f < test.count; f += 256) {
    const int k = static_cast<int>(std::min<std::int64_t>(256, test.count - f));
    active += model.evaluate(buf.range(test, f, k)).main_active;
  }
  return static_cast<double>(active) / static_cast<double>(test.count * train::kPixels);
}

// A checkpoint's weights, in whichever preset's layout they fit.
LiveModel load_checkpoint(const std::filesystem::path& path) {
  const train::Checkpoint c = train::read_checkpoint(path);
  LiveModel m;
  m.model = train::model_from_checkpoint(c, path, &m.variant);
  m.source = path.string();
  m.epochs = c.epoch + 1;
  return m;
}

// Trains on DATA's train part until the output is above zero on a share of the test pixels
// in [lo, hi] (the end of the first epoch where it is), at most `max_epochs` epochs.
LiveModel train_live(const std::filesystem::path& data, const train::TrainData& sets,
                     const std::string& variant, nn::OutputActivation output, std::uint64_t seed,
                     int max_epochs, double lo, double hi) {
  nn::ModelOptions opts = nn::ModelOptions::variant(variant);
  opts.output = output;  // the jobs' default is leaky (output_slope 0.01); relu is the strict form
  LiveModel m{nn::Model(opts, 1), "trained on " + data.string(), variant};
  train::RunSpec spec;
  spec.model = opts;
  spec.seed = seed;
  spec.epochs = max_epochs;
  struct Alive {};  // train_run has no early stop: the hook ends it by throwing
  try {
    train::train_run(spec, sets, [&](train::EpochEnd& e) {
      const auto p = e.model.params();
      std::copy(p.begin(), p.end(), m.model.params().begin());
      m.epochs = e.epoch + 1;
      m.main_active = e.metrics.main_active;
      if (m.main_active >= lo && m.main_active <= hi) throw Alive{};
    });
  } catch (const Alive&) {
  }
  return m;
}

int run(const Args& args) {
  ArgParser p(
      "efference bench detect DATA.h5 [--model CKPT] [--threads T] [--format json]",
      "Times the per-epoch detection measure on the test part of DATA.h5 under MIW and\n"
      "WS0..WS5, both paths with the masks of one live model: whole-image detection of every\n"
      "attenuated image, then the board-crop path. Prints the speed-up (whole / crops), the\n"
      "share of per-image counts that agree, and how much the masks change. Without --model\n"
      "it first trains a model on DATA.h5 until its output is alive.");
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
  p.option("threads", "T", "OpenMP threads (0 = all cores)", "1");
  p.option("format", "FMT", "text or json", "text");
  p.flag("soft", "also soft_poisson and soft_weighted (scale 0.01), with their solves");
  if (!p.parse(args)) return 0;
  const int threads = apply_threads(p);
  const std::string format = p.get("format"), variant = p.get("variant");
  if (format != "text" && format != "json")
    throw UsageError("--format: expected text or json, got '" + format + "'");
  if (variant != "paper" && variant != "as-coded")
    throw UsageError("--variant: expected paper or as-coded, got '" + variant + "'");
  const train::Scaling scaling = train::parse_scaling(p.get("scaling"));
  const std::string output = p.get("output");
  if (output != "leaky" && output != "relu")
    throw UsageError("--output: expected leaky or relu, got '" + output + "'");
  double lo = 0, hi = 0;
  char rest = 0;
  if (std::sscanf(p.get("alive").c_str(), "%lf:%lf%c", &lo, &hi, &rest) != 2 || !(lo <= hi))
    throw UsageError("--alive: expected LO:HI with LO <= HI, got '" + p.get("alive") + "'");
  const std::filesystem::path data = p.get("DATA.h5");

  const auto t_train = clock::now();
  LiveModel live;
  train::SampleSet test;
  if (p.has("model")) {
    live = load_checkpoint(p.get("model"));
    test = train::load_part(data, train::Part::Test);
    train::scale_inputs(test, scaling);
    live.main_active = main_active(live.model, test);
  } else {
    const train::TrainData sets = train::TrainData::load({{data}}, data, scaling);
    live = train_live(data, sets, variant,
                      output == "leaky" ? nn::OutputActivation::Leaky : nn::OutputActivation::Relu,
                      static_cast<std::uint64_t>(p.get_int("train-seed", 0, 1LL << 62)),
                      static_cast<int>(p.get_int("train-epochs", 1, 100000)), lo, hi);
    test = sets.test();
    if (live.main_active < lo || live.main_active > hi)
      std::fprintf(stderr,
                   "warning: after %d epochs the output is above zero on %.1f%% of the test "
                   "pixels, outside --alive %s\n",
                   live.epochs, 100 * live.main_active, p.get("alive").c_str());
  }
  const double train_s = since(t_train);

  const attenuate::DetectionImages images = attenuate::load_detection_images(data);
  auto conditions = attenuate::paper_conditions();
  const bool soft = p.flag_set("soft");
  if (soft)
    for (const attenuate::Condition& c : attenuate::soft_conditions()) conditions.push_back(c);
  auto t = clock::now();
  const attenuate::EpochDetector whole(images, conditions, attenuate::kReferenceThreshold,
                                       attenuate::DetectionPath::WholeImage);
  const double whole_setup_s = since(t);
  t = clock::now();
  const attenuate::EpochDetector crops(images, conditions);
  const double crops_setup_s = since(t);
  // Allocates the model's prediction workspace outside both timings.
  {
    std::vector<float> warm(static_cast<std::size_t>(std::min<std::int64_t>(test.count, 32)) *
                            train::kPixels);
    train::BatchBuffer buf(32);
    live.model.predict(buf.range(test, 0, static_cast<int>(warm.size() / train::kPixels)),
                       warm.data(), nullptr);
  }
  t = clock::now();
  const attenuate::EpochDetection w = whole.measure(live.model, test);
  const double whole_s = since(t);
  t = clock::now();
  const attenuate::EpochDetection f = crops.measure(live.model, test);
  const double fast_s = since(t);

  const std::int64_t n = images.count;
  std::int64_t same = 0, same_att = 0, att = 0, edited = 0;
  for (std::size_t c = 0; c < conditions.size(); ++c) {
    std::int64_t s = 0;
    for (std::int64_t i = 0; i < n; ++i)
      s += w.counts[c][static_cast<std::size_t>(i)] == f.counts[c][static_cast<std::size_t>(i)];
    same += s;
    if (conditions[c].attenuated) same_att += s, att += n, edited += w.edited[c];
  }
  const double total = static_cast<double>(n) * static_cast<double>(conditions.size());
  const double agreement = static_cast<double>(same) / total;
  const double agreement_att = static_cast<double>(same_att) / static_cast<double>(att);
  const double edited_share = static_cast<double>(edited) / static_cast<double>(att);
  const double changed_share = static_cast<double>(w.changed) / static_cast<double>(att);
  const double speedup = whole_s / fast_s;
  const bool fell_back = crops.path() != attenuate::DetectionPath::BoardCrops;
  if (w.changed == 0)
    std::fprintf(stderr,
                 "warning: the model's masks change no pixel of any image; both paths only "
                 "predict (train longer, or give --model a live run's checkpoint)\n");

  std::string means_w, means_f, names;
  for (std::size_t c = 0; c < conditions.size(); ++c) {
    char b[64];
    std::snprintf(b, sizeof b, "%s%.4f", c ? "," : "", w.mean_markers[c]);
    means_w += b;
    std::snprintf(b, sizeof b, "%s%.4f", c ? "," : "", f.mean_markers[c]);
    means_f += b;
    names += (c ? ",\"" : "\"") + conditions[c].name + "\"";
  }
  // soft_poisson's solves: every mask region on the whole-image path, those reaching a crop
  // on the other.
  char soft_json[256] = "";
  if (soft)
    std::snprintf(soft_json, sizeof soft_json,
                  ",\"soft\":{\"regions_whole\":%lld,\"unknowns_whole\":%lld,\"regions_fast\":%lld,"
                  "\"unknowns_fast\":%lld,\"max_relative_residual\":%.3g}",
                  static_cast<long long>(w.soft.regions), static_cast<long long>(w.soft.unknowns),
                  static_cast<long long>(f.soft.regions), static_cast<long long>(f.soft.unknowns),
                  std::max(w.soft.max_residual, f.soft.max_residual));
  if (format == "json") {
    std::printf(
        "{\"bench\":\"detect\",\"threads\":%d,\"images\":%lld,\"width\":%d,\"height\":%d,"
        "\"model\":{\"source\":\"%s\",\"variant\":\"%s\",\"scaling\":\"%s\",\"epochs\":%d,"
        "\"main_active\":%.4f,\"train_seconds\":%.2f},"
        "\"conditions\":[%s],\"edited_share\":%.4f,\"changed_share\":%.4f,"
        "\"whole\":{\"setup_seconds\":%.3f,\"seconds\":%.4f,\"images_per_s\":%.1f,"
        "\"detector_calls\":%lld,\"mean_markers\":[%s]},"
        "\"fast\":{\"path\":\"%s\",\"fallback\":\"%s\",\"boards\":%zu,"
        "\"raw_crop_agreement\":%.6f,\"predicted_images\":%lld,\"setup_seconds\":%.3f,\"seconds\":%"
        ".4f,"
        "\"images_per_s\":%.1f,\"changed_crops\":%lld,\"detector_calls\":%lld,"
        "\"exact_masks\":%lld,\"mean_markers\":[%s]},"
        "\"speedup\":%.3f,\"agreement\":%.6f,\"agreement_attenuated\":%.6f%s}\n",
        threads, static_cast<long long>(n), images.width, images.height, live.source.c_str(),
        live.variant.c_str(), train::to_string(scaling).c_str(), live.epochs, live.main_active,
        train_s, names.c_str(), edited_share, changed_share, whole_setup_s, whole_s,
        static_cast<double>(att) / whole_s, static_cast<long long>(w.detector_calls),
        means_w.c_str(), fell_back ? "whole-image" : "board-crops", crops.fallback_reason().c_str(),
        crops.boards().size(),
        static_cast<double>(crops.raw_crop_agreement()) / static_cast<double>(n),
        static_cast<long long>(crops.predicted_images()), crops_setup_s, fast_s,
        static_cast<double>(att) / fast_s, static_cast<long long>(f.changed),
        static_cast<long long>(f.detector_calls), static_cast<long long>(f.exact_masks),
        means_f.c_str(), speedup, agreement, agreement_att, soft_json);
  } else {
    std::printf(
        "bench detect: %lld test images (%dx%d), %lld attenuated image-conditions, %d "
        "thread(s)\n",
        static_cast<long long>(n), images.width, images.height, static_cast<long long>(att),
        threads);
    std::printf("  model     %s (%s, %d epochs, output active on %.1f%% of test pixels)\n",
                live.source.c_str(), live.variant.c_str(), live.epochs, 100 * live.main_active);
    std::printf("  masks     non-empty on %.1f%%, change pixels on %.1f%% of image-conditions\n",
                100 * edited_share, 100 * changed_share);
    std::printf("  whole     %.3f s (%.1f images/s, %lld detections)\n", whole_s,
                static_cast<double>(att) / whole_s, static_cast<long long>(w.detector_calls));
    if (fell_back) std::printf("  fast      whole images: %s\n", crops.fallback_reason().c_str());
    std::printf(
        "  fast      %.3f s (%.1f images/s; %zu boards, %lld images predicted, %lld changed "
        "crops, %lld detected)\n",
        fast_s, static_cast<double>(att) / fast_s, crops.boards().size(),
        static_cast<long long>(crops.predicted_images()), static_cast<long long>(f.changed),
        static_cast<long long>(f.detector_calls));
    std::printf("  speedup   %.2fx; per-image counts agree on %.4f%% (attenuated %.4f%%)\n",
                speedup, 100 * agreement, 100 * agreement_att);
    if (soft)
      std::printf(
          "  poisson   whole: %lld regions, %lld unknowns; fast: %lld regions, %lld unknowns; "
          "largest relative residual %.3g\n",
          static_cast<long long>(w.soft.regions), static_cast<long long>(w.soft.unknowns),
          static_cast<long long>(f.soft.regions), static_cast<long long>(f.soft.unknowns),
          std::max(w.soft.max_residual, f.soft.max_residual));
  }
  return 0;
}

Registrar reg{{"bench detect", "time attenuation + marker detection on a test set", run}};

}  // namespace
}  // namespace efference::cli
