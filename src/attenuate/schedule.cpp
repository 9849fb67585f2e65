#include "attenuate/schedule.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "robot/robot.hpp"

namespace efference::attenuate {

using robot::kPixels;

std::vector<double> sequence_positions(std::span<const std::int32_t> episode) {
  std::vector<double> a(episode.size(), 0.0);
  for (std::size_t begin = 0; begin < episode.size();) {
    std::size_t end = begin + 1;
    while (end < episode.size() && episode[end] == episode[begin]) ++end;
    const std::size_t n = end - begin;
    for (std::size_t f = 1; f < n; ++f)
      a[begin + f] = static_cast<double>(f) / static_cast<double>(n - 1);
    begin = end;
  }
  return a;
}

std::array<float, 3> ramp_weights(const Schedule& s, double a) {
  std::array<float, 3> w{};
  for (std::size_t k = 0; k < w.size(); ++k)
    w[k] = static_cast<float>((1.0 - a) * static_cast<double>(s.first[k]) +
                              a * static_cast<double>(s.second[k]));
  return w;
}

bool switch_takes_second(const float* miw_prediction, float threshold, float share) {
  const auto masked = std::count_if(miw_prediction, miw_prediction + kPixels,
                                    [threshold](float v) { return v > threshold; });
  return static_cast<double>(masked) > static_cast<double>(share) * kPixels;
}

ConditionPredictor::ConditionPredictor(const std::vector<Condition>& conditions,
                                       std::span<const double> positions, float threshold)
    : conditions_(conditions),
      positions_(positions),
      threshold_(threshold),
      ramp_(conditions.size()) {
  std::size_t switches = 0;
  for (const Condition& c : conditions)
    switches += c.schedule && c.schedule->kind == ScheduleKind::Switch;
  helper_.resize(switches ? 1 + 2 * switches : 0);
}

const std::array<float, 3>* ConditionPredictor::ramp_sets(std::size_t c,
                                                          std::span<const std::int64_t> samples) {
  std::vector<std::array<float, 3>>& sets = ramp_[c];
  sets.resize(samples.size());
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const auto i = static_cast<std::size_t>(samples[s]);
    if (i >= positions_.size())
      throw std::invalid_argument("ConditionPredictor: " + conditions_[c].name + " needs sample " +
                                  std::to_string(i) + "'s place in its sequence (have " +
                                  std::to_string(positions_.size()) + ")");
    sets[s] = ramp_weights(*conditions_[c].schedule, positions_[i]);
  }
  return sets.data();
}

void ConditionPredictor::predict(nn::Model& model, const nn::Batch& batch,
                                 std::span<const std::int64_t> samples,
                                 const std::vector<bool>& wanted, std::span<float* const> out) {
  if (samples.size() != static_cast<std::size_t>(batch.size))
    throw std::invalid_argument("ConditionPredictor: " + std::to_string(samples.size()) +
                                " samples for a batch of " + std::to_string(batch.size));
  const std::size_t cells = static_cast<std::size_t>(batch.size) * kPixels;
  weights_.clear();
  outs_.clear();
  std::size_t helpers = 1;     // helper_[0] is MIW's, where no wanted condition holds it
  const float* miw = nullptr;  // the MIW prediction the switch rule reads
  struct Switch {
    std::size_t c;
    const float *first, *second;
  };
  std::vector<Switch> switches;
  for (std::size_t c = 0; c < conditions_.size(); ++c) {
    if (!wanted[c]) continue;
    const Condition& cond = conditions_[c];
    if (!cond.schedule) {
      weights_.push_back({cond.weights ? &*cond.weights : nullptr});
      outs_.push_back(out[c]);
      if (cond.learned()) miw = out[c];
    } else if (cond.schedule->kind == ScheduleKind::Ramp) {
      weights_.push_back({ramp_sets(c, samples), true});
      outs_.push_back(out[c]);
    } else {
      Switch sw{c, nullptr, nullptr};
      for (const std::array<float, 3>* set : {&cond.schedule->first, &cond.schedule->second}) {
        std::vector<float>& h = helper_[helpers++];
        h.resize(cells);
        weights_.push_back({set});
        outs_.push_back(h.data());
        (sw.first ? sw.second : sw.first) = h.data();
      }
      switches.push_back(sw);
    }
  }
  if (!switches.empty() && !miw) {
    helper_[0].resize(cells);
    weights_.push_back({nullptr});
    outs_.push_back(helper_[0].data());
    miw = helper_[0].data();
  }
  model.predict_each(batch, weights_, outs_);
  for (const Switch& sw : switches) {
    const float share = conditions_[sw.c].schedule->switch_share;
    for (std::size_t s = 0; s < samples.size(); ++s) {
      const std::size_t at = s * kPixels;
      const float* from =
          switch_takes_second(miw + at, threshold_, share) ? sw.second + at : sw.first + at;
      std::copy(from, from + kPixels, out[sw.c] + at);
    }
  }
}

}  // namespace efference::attenuate
