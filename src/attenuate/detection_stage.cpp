#include "attenuate/detection_stage.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "attenuate/condition_masks.hpp"
#include "core/error.hpp"

namespace efference::attenuate {

namespace {

// detect.schedules, added after the other conditions, and detect.switch_share.
void read_schedules(const config::Config& t, std::set<std::string>& seen, DetectSettings& job) {
  const std::string key = t.where("schedules") + ": key 'detect.schedules'";
  for (const std::string& n : t.get_strings("schedules", {})) {
    Condition c = parse_condition(n, key);
    if (!c.schedule)
      throw ConfigError(key + ": '" + n +
                        "' is not a schedule; expected ramp_WSa_WSb or switch_WSa_WSb");
    if (!seen.insert(n).second)
      throw ConfigError(key + ": '" + n + "' is named twice (detect.conditions or here)");
    job.conditions.push_back(std::move(c));
  }
  job.switch_share = kSwitchShare;
  const auto is_switch = [](const Condition& c) {
    return c.schedule && c.schedule->kind == ScheduleKind::Switch;
  };
  if (t.has("switch_share")) {
    if (std::none_of(job.conditions.begin(), job.conditions.end(), is_switch))
      throw ConfigError(t.where("switch_share") +
                        ": key 'detect.switch_share' is the switch schedules' share and needs "
                        "a switch_WSa_WSb condition (detect.schedules)");
    job.switch_share = static_cast<float>(t.get_double("switch_share", kSwitchShare, 0.0, 1.0));
  }
  for (Condition& c : job.conditions)
    if (is_switch(c)) c.schedule->switch_share = job.switch_share;
}

}  // namespace

DetectSettings read_detect_settings(const config::Config& cfg) {
  DetectSettings job;
  if (!cfg.has("detect")) return job;
  const config::Config t = cfg.table("detect");
  job.enabled = true;
  std::vector<std::string> names;
  for (const Condition& c : paper_conditions()) names.push_back(c.name);
  names = t.get_strings("conditions", names);
  if (names.empty())
    throw ConfigError(t.where("conditions") +
                      ": detect.conditions is empty; expected names "
                      "from raw, MIW, WS0..WS5");
  job.threshold =
      static_cast<float>(t.get_double("threshold", nn::kReferenceMaskThreshold, 0.0, 1e6));
  job.soft = t.get_bool("soft", false);
  if (t.has("soft_scale")) {
    if (!job.soft)
      throw ConfigError(t.where("soft_scale") +
                        ": key 'detect.soft_scale' is soft_weighted's scale and needs "
                        "detect.soft = true");
    job.soft_scale = static_cast<float>(t.get_double("soft_scale", kSoftScale, 0.0, 1e6));
  }
  if (job.soft && !(job.soft_scale > job.threshold)) {
    const char* key = t.has("soft_scale") ? "soft_scale" : "threshold";
    throw ConfigError(t.where(key) + ": key 'detect." + key + "': soft_weighted's scale " +
                      std::to_string(job.soft_scale) + " must exceed detect.threshold " +
                      std::to_string(job.threshold) +
                      " (its weight rises from 0 at the threshold to 1 at the scale)");
  }
  std::set<std::string> seen;
  for (const std::string& n : names) {
    if (!seen.insert(n).second)
      throw ConfigError(t.where("conditions") + ": detect.conditions names '" + n + "' twice");
    Condition c = parse_condition(n, t.where("conditions"));
    if (c.soft() && !job.soft)
      throw ConfigError(t.where("conditions") + ": detect.conditions names '" + n +
                        "', a soft condition: set detect.soft = true");
    job.conditions.push_back(std::move(c));
  }
  if (job.soft)
    for (const Condition& c : soft_conditions())
      if (seen.insert(c.name).second) job.conditions.push_back(c);
  read_schedules(t, seen, job);
  for (Condition& c : job.conditions)
    if (c.blend == Blend::Weighted) c.soft_scale = job.soft_scale;
  return job;
}

namespace {

void append_detection_rows(const EpochDetector& detector, nn::Model& model,
                           const train::SampleSet& test, int experiment, int phase, int run,
                           int epoch, std::vector<metrics::MetricRow>& rows) {
  const EpochDetection d = detector.measure(model, test);
  const auto masks = condition_masks(model, test, detector.conditions(), detector.threshold(),
                                     detector.positions());
  for (std::size_t c = 0; c < d.mean_markers.size(); ++c) {
    const metrics::MetricRow key{
        std::to_string(experiment), phase, run, epoch, detector.conditions()[c].name, "markers",
        d.mean_markers[c]};
    rows.push_back(key);
    if (masks[c]) append_mask_rows(*masks[c], key, rows);
  }
}

}  // namespace

std::function<void(int, train::EpochEnd&)> detection_hook(const EpochDetector& detector) {
  return [&detector](int, train::EpochEnd& e) {
    append_detection_rows(detector, e.model, e.test, e.experiment, e.phase, e.spec.run, e.epoch,
                          e.rows);
  };
}

std::vector<metrics::MetricRow> DetectionStage::rows(nn::Model& model, const train::SampleSet& test,
                                                     int experiment, int phase, int run,
                                                     int epoch) const {
  std::vector<metrics::MetricRow> out;
  append_detection_rows(detector_, model, test, experiment, phase, run, epoch, out);
  return out;
}

DetectionStage::DetectionStage(const DetectSettings& job, const std::filesystem::path& test)
    : test_(test),
      images_(load_detection_images(test)),
      detector_(images_, job.conditions, job.threshold) {}

std::string DetectionStage::describe() const {
  long raw = 0;
  for (int c : detector_.raw_counts()) raw += c;
  char b[512];
  std::snprintf(b, sizeof b,
                "%zu conditions after every epoch on %lld test images of %s (%dx%d); raw: %.3f "
                "markers per image",
                detector_.conditions().size(), static_cast<long long>(images_.count), test_.c_str(),
                images_.width, images_.height,
                static_cast<double>(raw) / static_cast<double>(images_.count));
  std::string s = b;
  for (const Condition& c : detector_.conditions())
    if (c.blend == Blend::Weighted) {
      std::snprintf(b, sizeof b, "; soft_weighted's scale %g", static_cast<double>(c.soft_scale));
      s += b;
    }
  for (const Condition& c : detector_.conditions())
    if (c.schedule && c.schedule->kind == ScheduleKind::Switch) {
      std::snprintf(b, sizeof b, "; switch share %g",
                    static_cast<double>(c.schedule->switch_share));
      s += b;
      break;
    }
  if (detector_.path() == DetectionPath::BoardCrops)
    s += "; counted in " + std::to_string(detector_.boards().size()) +
         " board crops (the whole-image count on " +
         std::to_string(detector_.raw_crop_agreement()) + " raw images)";
  else
    s += "; detected on whole images (board crops not used: " + detector_.fallback_reason() + ")";
  return s;
}

std::uint64_t DetectionStage::progress_units(const nn::ModelOptions& model) const {
  const nn::Model m(model, 0);
  // Each attenuated condition is predicted twice: by the detection's paths and by
  // condition_masks (the soft ones there share MIW's prediction).
  std::size_t attenuated = 0;
  for (const Condition& c : detector_.conditions())
    attenuated += c.attenuated + (c.attenuated && !c.soft());
  const double predicted = static_cast<double>(images_.count) * static_cast<double>(attenuated);
  return static_cast<std::uint64_t>(
      std::ceil(predicted * m.predict_flops_per_sample() / m.train_flops_per_sample()));
}

std::unique_ptr<DetectionStage> make_detection_stage(const DetectSettings& job,
                                                     const std::filesystem::path& test) {
  return job.enabled ? std::make_unique<DetectionStage>(job, test) : nullptr;
}

}  // namespace efference::attenuate
