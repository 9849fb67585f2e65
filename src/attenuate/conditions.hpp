#pragma once
// The conditions under which markers are counted (the paper, sec. III and Table II):
//   raw   frame t+1 as the camera saw it;
//   MIW   attenuated with the prediction made with the learned integration weights;
//   WSk   attenuated with the prediction made with a fixed weight set (v, p, m), used as
//         given (no renormalisation), as the authors' custom-fusion model did.
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace efference::attenuate {

struct Condition {
  std::string name;
  bool attenuated = true;                       // false: raw
  std::optional<std::array<float, 3>> weights;  // nullopt: the learned MIW
};

// The reference's WS0..WS5 (visual, proprioceptive, motor).
const std::vector<std::array<float, 3>>& weight_sets();

// "raw", "MIW" or "WS0".."WS5". Throws InputError naming `where` and the accepted names.
Condition parse_condition(const std::string& name, const std::string& where);
// raw, MIW, WS0..WS5: the paper's eight.
std::vector<Condition> paper_conditions();

}  // namespace efference::attenuate
