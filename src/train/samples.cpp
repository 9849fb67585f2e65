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

std::vector<const SampleSet*> replay_pool(std::span<const SampleSet* const> phases, int phase) {
  std::vector<const SampleSet*> pool;
  const SampleSet* own = phases[static_cast<std::size_t>(phase)];
  for (const SampleSet* s : phases.first(static_cast<std::size_t>(phase)))
    if (s != own && std::find(pool.begin(), pool.end(), s) == pool.end()) pool.push_back(s);
  return pool;
}

std::int64_t replay_count(std::int64_t n, double replay) {
  if (n < 1 || !(replay > 0)) return 0;
  const auto r = static_cast<std::int64_t>(std::floor(replay * static_cast<double>(n)));
  return std::min(r, n - 1);
}

std::vector<SampleRef> epoch_order(std::span<const SampleSet* const> phases, int phase,
                                   double replay, std::uint64_t run_seed, int epoch) {
  const SampleSet* own = phases[static_cast<std::size_t>(phase)];
  const std::vector<std::int64_t> perm = epoch_permutation(own->count, run_seed, phase, epoch);
  const std::vector<const SampleSet*> pool = replay_pool(phases, phase);
  std::int64_t pooled = 0;
  for (const SampleSet* s : pool) pooled += s->count;
  const std::int64_t r = pooled > 0 ? replay_count(own->count, replay) : 0;
  std::vector<SampleRef> order;
  order.reserve(perm.size());
  for (std::size_t i = 0; i + static_cast<std::size_t>(r) < perm.size(); ++i)
    order.push_back({own, perm[i]});
  if (r == 0) return order;
  Rng rng(run_seed, "replay",
          {static_cast<std::uint64_t>(phase), static_cast<std::uint64_t>(epoch)});
  for (std::int64_t i = 0; i < r; ++i) {
    auto at = static_cast<std::int64_t>(rng.below(static_cast<std::uint64_t>(pooled)));
    std::size_t s = 0;
    while (at >= pool[s]->count) at -= pool[s++]->count;
    order.push_back({pool[s], at});
  }
  rng.shuffle(order.begin(), order.end());
  return order;
}

BatchBuffer::BatchBuffer(int capacity)
    : capacity_(capacity),
      image_(static_cast<std::size_t>(capacity) * kPixels),
      joints_(static_cast<std::size_t>(capacity) * kJoints),
      commands_(static_cast<std::size_t>(capacity) * kJoints),
      flow_(static_cast<std::size_t>(capacity) * kPixels),
      source_(static_cast<std::size_t>(capacity) * kPixels) {}

void BatchBuffer::check_capacity(std::size_t k) const {
  if (k > static_cast<std::size_t>(capacity_))
    throw std::invalid_argument("BatchBuffer::gather: more samples than capacity");
}

// Sample `index` of `set` into slot b.
void BatchBuffer::copy(std::size_t b, const SampleSet& set, std::int64_t index) {
  // A table of v / 255 (true division, as the authors' numpy code), not v * (1/255).
  static const std::array<float, 256> kByte = [] {
    std::array<float, 256> t{};
    for (int v = 0; v < 256; ++v) t[static_cast<std::size_t>(v)] = static_cast<float>(v) / 255.0f;
    return t;
  }();
  const auto s = static_cast<std::size_t>(index);
  const std::uint8_t* im = set.image.data() + s * kPixels;
  for (int k = 0; k < kPixels; ++k) image_[b * kPixels + k] = kByte[im[k]];
  std::copy_n(set.joints.data() + s * kJoints, kJoints, joints_.data() + b * kJoints);
  std::copy_n(set.commands.data() + s * kJoints, kJoints, commands_.data() + b * kJoints);
  std::copy_n(set.flow.data() + s * kPixels, kPixels, flow_.data() + b * kPixels);
  if (set.has_source())
    std::copy_n(set.source.data() + s * kPixels, kPixels, source_.data() + b * kPixels);
}

nn::Batch BatchBuffer::view(std::size_t k, bool with_source) const {
  nn::Batch batch;
  batch.size = static_cast<int>(k);
  batch.image = image_.data();
  batch.joints = joints_.data();
  batch.commands = commands_.data();
  batch.flow = flow_.data();
  batch.source = with_source ? source_.data() : nullptr;
  return batch;
}

nn::Batch BatchBuffer::gather(const SampleSet& set, std::span<const std::int64_t> idx) {
  check_capacity(idx.size());
  for (std::size_t b = 0; b < idx.size(); ++b) copy(b, set, idx[b]);
  return view(idx.size(), set.has_source());
}

nn::Batch BatchBuffer::gather(std::span<const SampleRef> refs) {
  check_capacity(refs.size());
  bool with_source = !refs.empty();
  for (std::size_t b = 0; b < refs.size(); ++b) {
    copy(b, *refs[b].set, refs[b].index);
    with_source = with_source && refs[b].set->has_source();
  }
  return view(refs.size(), with_source);
}

nn::Batch BatchBuffer::range(const SampleSet& set, std::int64_t first, int k) {
  std::vector<std::int64_t> idx(static_cast<std::size_t>(k));
  std::iota(idx.begin(), idx.end(), first);
  return gather(set, idx);
}

}  // namespace efference::train
