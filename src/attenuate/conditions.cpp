#include "attenuate/conditions.hpp"

#include <cassert>

#include "core/error.hpp"
#include "metrics/metrics.hpp"

namespace efference::attenuate {

const std::vector<std::array<float, 3>>& weight_sets() {
  static const std::vector<std::array<float, 3>> ws = {{0.6f, 0.3f, 0.1f}, {0.5f, 0.3f, 0.2f},
                                                       {0.3f, 0.4f, 0.3f}, {0.45f, 0.1f, 0.45f},
                                                       {0.2f, 0.3f, 0.5f}, {0.1f, 0.3f, 0.6f}};
  assert(ws.size() == static_cast<std::size_t>(metrics::kWeightSets));
  return ws;
}

Condition parse_condition(const std::string& name, const std::string& where) {
  if (name == "raw") return {name, false, std::nullopt};
  if (name == "MIW") return {name, true, std::nullopt};
  if (name == metrics::kSoftPoisson) return {name, true, std::nullopt, Blend::Poisson};
  if (name == metrics::kSoftWeighted) return {name, true, std::nullopt, Blend::Weighted};
  const auto& ws = weight_sets();
  if (name.size() == 3 && name.compare(0, 2, "WS") == 0 && name[2] >= '0' &&
      name[2] < static_cast<char>('0' + ws.size()))
    return {name, true, ws[static_cast<std::size_t>(name[2] - '0')]};
  const std::string last = std::to_string(ws.size() - 1);
  if (const auto s = metrics::parse_schedule_name(name)) {
    Condition c{name, true, std::nullopt};
    c.schedule =
        Schedule{s->kind == metrics::kRamp ? ScheduleKind::Ramp : ScheduleKind::Switch,
                 ws[static_cast<std::size_t>(s->first)], ws[static_cast<std::size_t>(s->second)]};
    return c;
  }
  for (const char* kind : {metrics::kRamp, metrics::kSwitch})
    if (name.rfind(kind, 0) == 0)
      throw InputError(where + ": condition '" + name + "' is not a schedule: expected " + kind +
                       "_WSa_WSb, with a and b two different sets of WS0..WS" + last);
  throw InputError(where + ": condition '" + name + "' is not raw, MIW, WS0..WS" + last + ", " +
                   metrics::kSoftPoisson + ", " + metrics::kSoftWeighted +
                   ", ramp_WSa_WSb or switch_WSa_WSb");
}

std::vector<Condition> paper_conditions() {
  std::vector<Condition> c;
  for (const std::string& n : metrics::condition_names())
    c.push_back(parse_condition(n, "paper_conditions"));
  return c;
}

std::vector<Condition> soft_conditions() {
  std::vector<Condition> c;
  for (const std::string& n : metrics::soft_condition_names())
    c.push_back(parse_condition(n, "soft_conditions"));
  return c;
}

}  // namespace efference::attenuate
