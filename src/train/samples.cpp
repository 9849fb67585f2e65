#include "train/samples.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/error.hpp"
#include "core/rng.hpp"

namespace efference::train {

Scaling parse_scaling(const std::string& s) {
  if (s == "limits") return Scaling::Limits;
  if (s == "as-coded") return Scaling::AsCoded;
  throw std::invalid_argument("parse_scaling: expected \"limits\" or \"as-coded\", got \"" + s +
                              "\"");
}

std::string to_string(Scaling s) { return s == Scaling::Limits ? "limits" : "as-coded"; }

void SampleSet::resize(std::int64_t n, bool with_source) {
  count = n;
  const auto un = static_cast<std::size_t>(n);
  image.resize(un * kPixels);
  joints.resize(un * kJoints);
  commands.resize(un * kJoints);
  flow.resize(un * kPixels);
  source.resize(with_source ? un * kPixels : 0);
}

void SampleSet::append(const SampleSet& o) {
  image.insert(image.end(), o.image.begin(), o.image.end());
  joints.insert(joints.end(), o.joints.begin(), o.joints.end());
  commands.insert(commands.end(), o.commands.begin(), o.commands.end());
  // A source map survives only if both parts have one.
  const bool both = (count == 0 || has_source()) && o.has_source();
  flow.insert(flow.end(), o.flow.begin(), o.flow.end());
  if (both)
    source.insert(source.end(), o.source.begin(), o.source.end());
  else
    source.clear();
  count += o.count;
}

MinMax MinMax::limits() { return {robot::kJointMinDeg, robot::kJointMaxDeg}; }

MinMax MinMax::fit(std::span<const float> rows, std::int64_t count) {
  MinMax s;
  if (count <= 0) return s;
  for (int j = 0; j < kJoints; ++j) s.lo[j] = s.hi[j] = rows[static_cast<std::size_t>(j)];
  for (std::int64_t i = 0; i < count; ++i)
    for (int j = 0; j < kJoints; ++j) {
      const float x = rows[static_cast<std::size_t>(i * kJoints + j)];
      s.lo[j] = std::min(s.lo[j], x);
      s.hi[j] = std::max(s.hi[j], x);
    }
  return s;
}

void MinMax::apply(std::span<float> rows) const {
  std::array<float, kJoints> inv{};
  for (int j = 0; j < kJoints; ++j) inv[j] = hi[j] > lo[j] ? 1.0f / (hi[j] - lo[j]) : 0.0f;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto j = i % kJoints;
    rows[i] = (rows[i] - lo[j]) * inv[j];
  }
}

void scale_inputs(SampleSet& set, Scaling scaling) {
  if (scaling == Scaling::Limits) {
    MinMax::limits().apply(set.joints);
    MinMax::limits().apply(set.commands);
  } else {
    MinMax::fit(set.joints, set.count).apply(set.joints);
    MinMax::fit(set.commands, set.count).apply(set.commands);
  }
}

std::vector<std::int64_t> epoch_permutation(std::int64_t n, std::uint64_t run_seed, int phase,
                                            int epoch) {
  std::vector<std::int64_t> p(static_cast<std::size_t>(n));
  std::iota(p.begin(), p.end(), std::int64_t{0});
  Rng rng(run_seed, "shuffle",
          {static_cast<std::uint64_t>(phase), static_cast<std::uint64_t>(epoch)});
  rng.shuffle(p.begin(), p.end());
  return p;
}

BatchBuffer::BatchBuffer(int capacity)
    : capacity_(capacity),
      image_(static_cast<std::size_t>(capacity) * kPixels),
      joints_(static_cast<std::size_t>(capacity) * kJoints),
      commands_(static_cast<std::size_t>(capacity) * kJoints),
      flow_(static_cast<std::size_t>(capacity) * kPixels),
      source_(static_cast<std::size_t>(capacity) * kPixels) {}

nn::Batch BatchBuffer::gather(const SampleSet& set, std::span<const std::int64_t> idx) {
  if (static_cast<int>(idx.size()) > capacity_)
    throw std::invalid_argument("BatchBuffer::gather: more samples than capacity");
  // A table of v / 255 (true division, as the authors' numpy code), not v * (1/255).
  static const std::array<float, 256> kByte = [] {
    std::array<float, 256> t{};
    for (int v = 0; v < 256; ++v) t[static_cast<std::size_t>(v)] = static_cast<float>(v) / 255.0f;
    return t;
  }();
  for (std::size_t b = 0; b < idx.size(); ++b) {
    const auto s = static_cast<std::size_t>(idx[b]);
    const std::uint8_t* im = set.image.data() + s * kPixels;
    for (int k = 0; k < kPixels; ++k) image_[b * kPixels + k] = kByte[im[k]];
    std::copy_n(set.joints.data() + s * kJoints, kJoints, joints_.data() + b * kJoints);
    std::copy_n(set.commands.data() + s * kJoints, kJoints, commands_.data() + b * kJoints);
    std::copy_n(set.flow.data() + s * kPixels, kPixels, flow_.data() + b * kPixels);
    if (set.has_source())
      std::copy_n(set.source.data() + s * kPixels, kPixels, source_.data() + b * kPixels);
  }
  nn::Batch batch;
  batch.size = static_cast<int>(idx.size());
  batch.image = image_.data();
  batch.joints = joints_.data();
  batch.commands = commands_.data();
  batch.flow = flow_.data();
  batch.source = set.has_source() ? source_.data() : nullptr;
  return batch;
}

nn::Batch BatchBuffer::range(const SampleSet& set, std::int64_t first, int k) {
  std::vector<std::int64_t> idx(static_cast<std::size_t>(k));
  std::iota(idx.begin(), idx.end(), first);
  return gather(set, idx);
}

}  // namespace efference::train
