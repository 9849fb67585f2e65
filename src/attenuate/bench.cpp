#include "attenuate/bench.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "train/evaluate.hpp"
#include "train/loader.hpp"
#include "train/trainer.hpp"

namespace efference::attenuate {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

struct LiveModel {
  nn::Model model{nn::ModelOptions::paper(), 1};
  std::string source, variant;
  int epochs = 0;
  double main_active = 0;
};

double main_active(nn::Model& model, const train::SampleSet& test, float threshold) {
  train::BatchBuffer buf(256);
  std::int64_t active = 0;
  for (std::int64_t f = 0; f < test.count; f += 256) {
    const int k = static_cast<int>(std::min<std::int64_t>(256, test.count - f));
    active += model.evaluate(buf.range(test, f, k), threshold).main_active;
  }
  return static_cast<double>(active) / static_cast<double>(test.count * train::kPixels);
}

// Trains on DATA's train part until the output is above zero on a share of the test pixels
// in [lo, hi] (the end of the first epoch where it is), at most `train_epochs` epochs.
LiveModel train_live(const DetectBenchOptions& o, const train::TrainData& sets) {
  nn::ModelOptions opts = nn::ModelOptions::variant(o.variant);
  opts.output =
      o.output;  // the jobs' default is leaky (output_slope 0.01); relu is the strict form
  LiveModel m{nn::Model(opts, 1), "trained on " + o.data.string(), o.variant};
  train::RunSpec spec;
  spec.model = opts;
  spec.seed = o.train_seed;
  spec.epochs = o.train_epochs;
  spec.mask_threshold = o.threshold;
  struct Alive {};  // train_run has no early stop: the hook ends it by throwing
  try {
    train::train_run(spec, sets, [&](train::EpochEnd& e) {
      const auto p = e.model.params();
      std::copy(p.begin(), p.end(), m.model.params().begin());
      m.epochs = e.epoch + 1;
      m.main_active = e.metrics.main_active;
      if (m.main_active >= o.alive_lo && m.main_active <= o.alive_hi) throw Alive{};
    });
  } catch (const Alive&) {
  }
  return m;
}

// The model and its scaled test part: a checkpoint's, or one trained here.
LiveModel live_model(const DetectBenchOptions& o, train::SampleSet& test) {
  if (!o.model) {
    const train::TrainData sets = train::TrainData::load({{o.data}}, o.data, o.scaling);
    LiveModel m = train_live(o, sets);
    test = sets.test();
    return m;
  }
  train::SavedModel saved = train::load_saved_model(*o.model);
  LiveModel m{std::move(saved.model), o.model->string(), saved.variant, saved.epoch + 1};
  test = train::load_part(o.data, train::Part::Test);
  train::scale_inputs(test, o.scaling);
  m.main_active = main_active(m.model, test, o.threshold);
  return m;
}

// Allocates the model's prediction workspace outside both timings.
void warm_up(nn::Model& model, const train::SampleSet& test) {
  const int k = static_cast<int>(std::min<std::int64_t>(test.count, 32));
  std::vector<float> warm(static_cast<std::size_t>(k) * train::kPixels);
  train::BatchBuffer buf(32);
  model.predict(buf.range(test, 0, k), warm.data(), nullptr);
}

PathTiming timed(const DetectionImages& images, const std::vector<Condition>& conditions,
                 float threshold, DetectionPath path, nn::Model& model,
                 const train::SampleSet& test, std::optional<EpochDetector>& keep) {
  PathTiming t;
  auto start = Clock::now();
  keep.emplace(images, conditions, threshold, path);
  t.setup_seconds = since(start);
  start = Clock::now();
  t.detection = keep->measure(model, test);
  t.seconds = since(start);
  return t;
}

// Per-image agreement of the two paths' counts, and the masks' reach.
void compare_paths(DetectBench& b, const std::vector<Condition>& conditions) {
  const EpochDetection &w = b.whole.detection, &f = b.crops.detection;
  std::int64_t same = 0, same_att = 0, att = 0, edited = 0;
  for (std::size_t c = 0; c < conditions.size(); ++c) {
    std::int64_t s = 0;
    for (std::size_t i = 0; i < static_cast<std::size_t>(b.images); ++i)
      s += w.counts[c][i] == f.counts[c][i];
    same += s;
    if (conditions[c].attenuated) same_att += s, att += b.images, edited += w.edited[c];
  }
  b.attenuated = att;
  b.agreement = double(same) / (double(b.images) * double(conditions.size()));
  b.agreement_attenuated = double(same_att) / double(att);
  b.edited_share = double(edited) / double(att);
  b.changed_share = double(w.changed) / double(att);
  b.speedup = b.whole.seconds / b.crops.seconds;
}

}  // namespace

DetectBench bench_detect(const DetectBenchOptions& o, int threads) {
  DetectBench b;
  b.threads = threads;
  const auto t_model = Clock::now();
  train::SampleSet test;
  LiveModel live = live_model(o, test);
  b.train_seconds = since(t_model);
  b.model_source = live.source, b.variant = live.variant, b.epochs = live.epochs;
  b.main_active = live.main_active;
  b.scaling = train::to_string(o.scaling);

  const DetectionImages images = load_detection_images(o.data);
  auto conditions = paper_conditions();
  if (o.soft)
    for (const Condition& c : soft_conditions()) conditions.push_back(c);
  for (const Condition& c : conditions) b.conditions.push_back(c.name);
  b.soft = o.soft;
  b.images = images.count, b.width = images.width, b.height = images.height;
  warm_up(live.model, test);
  std::optional<EpochDetector> whole, crops;
  b.whole =
      timed(images, conditions, o.threshold, DetectionPath::WholeImage, live.model, test, whole);
  b.crops =
      timed(images, conditions, o.threshold, DetectionPath::BoardCrops, live.model, test, crops);
  b.fell_back = crops->path() != DetectionPath::BoardCrops;
  b.fallback_reason = crops->fallback_reason();
  b.boards = crops->boards().size();
  b.raw_crop_agreement = double(crops->raw_crop_agreement()) / double(b.images);
  b.predicted_images = crops->predicted_images();
  compare_paths(b, conditions);
  return b;
}

}  // namespace efference::attenuate
