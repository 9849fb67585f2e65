#pragma once
// The conditions under which markers are counted (the paper, sec. III and Table II):
//   raw   frame t+1 as the camera saw it;
//   MIW   attenuated with the prediction made with the learned integration weights;
//   WSk   attenuated with the prediction made with a fixed weight set (v, p, m), used as
//         given (no renormalisation), as the authors' custom-fusion model did.
// and the two soft attenuations the paper names as future work (soft_blend.hpp),
// both with MIW's prediction and mask, only with `[detect] soft = true`:
//   soft_poisson   the background blended in over the mask in the gradient domain;
//   soft_weighted  the background mixed in by a weight that grows with the prediction.
// and the weightings its conclusion proposes, "not fixed for the entire duration of the test
// sequence" (`[detect] schedules`), between two different fixed sets WSa and WSb:
//   ramp_WSa_WSb    within each test sequence (the test part's consecutive frames of one
//                   episode, schedule.hpp) the weights go linearly from WSa at its first
//                   frame to WSb at its last: frame f of n gets (1 - f/(n-1)) WSa + f/(n-1)
//                   WSb, exactly WSa and WSb at the ends (a one-frame sequence gets WSa);
//   switch_WSa_WSb  per frame WSa, or WSb where the frame's MIW prediction masks more than
//                   switch_share of its cells: the arm's share of the frame as the model
//                   itself sees it, not the renderer's truth.
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace efference::attenuate {

// How an attenuated condition puts the background into the frame.
enum class Blend { Paste, Poisson, Weighted };

// soft_weighted's default scale s (detect.soft_scale): the weight reaches 1 where the
// prediction reaches s (soft_blend.hpp).
inline constexpr float kSoftScale = 0.01f;

// switch_WSa_WSb's default share (detect.switch_share): a frame whose MIW mask covers more
// than a tenth of its cells takes WSb. A tenth is the median share of the frame the arm
// covers over a DS1 test part (0.11 over exp. 1's, analysis/reproduction/paper/sequence/
// frames.csv), so that on DS1 each set holds for about half of the frames.
inline constexpr float kSwitchShare = 0.1f;

enum class ScheduleKind { Ramp, Switch };

struct Schedule {
  ScheduleKind kind = ScheduleKind::Ramp;
  std::array<float, 3> first{}, second{};  // WSa, WSb
  float switch_share = kSwitchShare;       // Switch only
};

struct Condition {
  std::string name;
  bool attenuated = true;                       // false: raw
  std::optional<std::array<float, 3>> weights;  // nullopt: the learned MIW, or a schedule
  Blend blend = Blend::Paste;
  float soft_scale = kSoftScale;       // soft_weighted's s
  std::optional<Schedule> schedule{};  // a weighting that varies over the test set
  bool soft() const { return blend != Blend::Paste; }
  bool learned() const { return attenuated && !weights && !schedule; }  // MIW's prediction
};

// The reference's WS0..WS5 (visual, proprioceptive, motor).
const std::vector<std::array<float, 3>>& weight_sets();

// "raw", "MIW", "WS0".."WS5", "soft_poisson", "soft_weighted", "ramp_WSa_WSb" or
// "switch_WSa_WSb". Throws InputError naming `where` and the accepted names.
Condition parse_condition(const std::string& name, const std::string& where);
// raw, MIW, WS0..WS5: the paper's eight.
std::vector<Condition> paper_conditions();
// soft_poisson, soft_weighted.
std::vector<Condition> soft_conditions();

}  // namespace efference::attenuate
