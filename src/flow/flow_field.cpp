#include "flow/flow_field.hpp"

#include <cmath>

namespace efference::flow {

std::vector<float> magnitude(const FlowField& f, float scale) {
  std::vector<float> m(f.u.size());
  const float inv = 1.0f / scale;
  for (std::size_t i = 0; i < m.size(); ++i)
    m[i] = std::sqrt(f.u[i] * f.u[i] + f.v[i] * f.v[i]) * inv;
  return m;
}

std::vector<float> direction(const FlowField& f) {
  std::vector<float> d(f.u.size());
  // std::atan2(0, 0) is 0 for +0, but +-pi for a -0 component; zero motion has no
  // direction, so it is 0 whatever the signs.
  for (std::size_t i = 0; i < d.size(); ++i)
    d[i] = (f.u[i] == 0.0f && f.v[i] == 0.0f) ? 0.0f : std::atan2(f.v[i], f.u[i]);
  return d;
}

}  // namespace efference::flow
