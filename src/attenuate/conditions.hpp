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

struct Condition {
  std::string name;
  bool attenuated = true;                       // false: raw
  std::optional<std::array<float, 3>> weights;  // nullopt: the learned MIW
  Blend blend = Blend::Paste;
  float soft_scale = kSoftScale;  // soft_weighted's s
  bool soft() const { return blend != Blend::Paste; }
};

// The reference's WS0..WS5 (visual, proprioceptive, motor).
const std::vector<std::array<float, 3>>& weight_sets();

// "raw", "MIW", "WS0".."WS5", "soft_poisson" or "soft_weighted". Throws InputError naming
// `where` and the accepted names.
Condition parse_condition(const std::string& name, const std::string& where);
// raw, MIW, WS0..WS5: the paper's eight.
std::vector<Condition> paper_conditions();
// soft_poisson, soft_weighted.
std::vector<Condition> soft_conditions();

}  // namespace efference::attenuate
