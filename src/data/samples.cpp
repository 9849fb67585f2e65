#include <cassert>

#include "data/dataset.hpp"

namespace efference::data {

void Samples::append(const Samples& other) {
  if (count == 0 && image.empty()) {
    hi_width = other.hi_width;
    hi_height = other.hi_height;
  }
  assert(other.hi_width == hi_width && other.hi_height == hi_height);
  auto cat = [](auto& dst, const auto& src) { dst.insert(dst.end(), src.begin(), src.end()); };
  cat(image, other.image);
  cat(image_hi, other.image_hi);
  cat(joints, other.joints);
  cat(commands, other.commands);
  cat(flow, other.flow);
  cat(time, other.time);
  cat(marker_visible, other.marker_visible);
  cat(source, other.source);
  cat(episode, other.episode);
  cat(flow_true, other.flow_true);
  cat(flow_true_valid, other.flow_true_valid);
  cat(flow_direction, other.flow_direction);
  count += other.count;
}

void Samples::resize(std::int64_t n, int hi_w, int hi_h, bool with_hi, bool with_flow_true,
                     bool with_direction) {
  const auto un = static_cast<std::size_t>(n);
  const std::size_t px = static_cast<std::size_t>(kImage) * kImage;
  count = n;
  hi_width = hi_w;
  hi_height = hi_h;
  image.resize(un * px);
  image_hi.resize(with_hi ? un * static_cast<std::size_t>(hi_w) * hi_h : 0);
  joints.resize(un * kJoints);
  commands.resize(un * kJoints);
  flow.resize(un * px);
  time.resize(un);
  marker_visible.resize(un * kMarkers);
  source.resize(un * px);
  episode.resize(un);
  flow_true.resize(with_flow_true ? un * px * 2 : 0);
  flow_true_valid.resize(with_flow_true ? un * px : 0);
  flow_direction.resize(with_direction ? un * px : 0);
}

}  // namespace efference::data
