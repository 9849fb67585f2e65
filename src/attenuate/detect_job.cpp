#include "attenuate/detect_job.hpp"

#include <set>

#include "core/error.hpp"

namespace efference::attenuate {

DetectJob read_detect_job(const config::Config& cfg) {
  DetectJob job;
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
  std::set<std::string> seen;
  for (const std::string& n : names) {
    if (!seen.insert(n).second)
      throw ConfigError(t.where("conditions") + ": detect.conditions names '" + n + "' twice");
    job.conditions.push_back(parse_condition(n, t.where("conditions")));
  }
  job.threshold = static_cast<float>(t.get_double("threshold", kReferenceThreshold, 0.0, 1e6));
  return job;
}

std::function<void(int, train::EpochEnd&)> detection_hook(const EpochDetector& detector) {
  return [&detector](int, train::EpochEnd& e) {
    const EpochDetection d = detector.measure(e.model, e.test);
    for (std::size_t c = 0; c < d.mean_markers.size(); ++c)
      e.rows.push_back({e.spec.experiment, e.phase, e.spec.run, e.epoch,
                        detector.conditions()[c].name, "markers", d.mean_markers[c]});
  };
}

}  // namespace efference::attenuate
