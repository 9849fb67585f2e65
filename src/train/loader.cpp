#include "train/loader.hpp"

#include <cmath>
#include <map>
#include <set>

#include "core/error.hpp"
#include "data/dataset.hpp"

namespace efference::train {

namespace {

constexpr std::int64_t kBlock = 2048;  // samples per read: bounds the reader's extra arrays

template <class T>
void check_size(const std::filesystem::path& path, const char* field, const std::vector<T>& v,
                std::int64_t count, std::int64_t per_sample) {
  if (static_cast<std::int64_t>(v.size()) != count * per_sample)
    throw InputError(path.string() + ": /samples/" + field + " holds " + std::to_string(v.size()) +
                     " values for " + std::to_string(count) + " samples, expected " +
                     std::to_string(per_sample) + " per sample");
}

void check_finite(const std::filesystem::path& path, const char* field, const std::vector<float>& v,
                  std::int64_t first, std::int64_t per_sample) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw InputError(path.string() + ": /samples/" + field + " of sample " +
                       std::to_string(first + static_cast<std::int64_t>(i) / per_sample) +
                       " is not finite");
}

}  // namespace

std::pair<std::int64_t, std::int64_t> part_range(std::int64_t samples, std::int64_t episode_samples,
                                                 Part part) {
  // Episode boundaries follow from the fixed episode length, so the split needs no read.
  std::vector<std::int32_t> episode;
  if (episode_samples > 0) {
    episode.resize(static_cast<std::size_t>(samples));
    for (std::int64_t i = 0; i < samples; ++i)
      episode[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(i / episode_samples);
  }
  const std::int64_t cut = split_index(samples, episode);
  return part == Part::Train ? std::pair{std::int64_t{0}, cut} : std::pair{cut, samples};
}

SampleSet load_part(const std::filesystem::path& path, Part part) {
  const data::DatasetInfo info = data::read_info(path);
  if (info.schema_version != data::kSchemaVersion)
    throw InputError(path.string() + ": schema version " + std::to_string(info.schema_version) +
                     ", this build reads " + std::to_string(data::kSchemaVersion));
  static_assert(data::kImage == nn::kImage && data::kJoints == nn::kJoints);
  const auto [begin, end] = part_range(info.samples, info.episode_samples, part);

  SampleSet set;
  set.resize(end - begin);
  for (std::int64_t first = begin; first < end; first += kBlock) {
    const std::int64_t n = std::min(kBlock, end - first);
    const data::Samples s = data::read_samples(path, first, n, false);
    if (s.count != n)
      throw InputError(path.string() + ": read " + std::to_string(s.count) + " samples at " +
                       std::to_string(first) + ", expected " + std::to_string(n));
    check_size(path, "image", s.image, n, kPixels);
    check_size(path, "joints", s.joints, n, kJoints);
    check_size(path, "commands", s.commands, n, kJoints);
    check_size(path, "flow", s.flow, n, kPixels);
    check_finite(path, "joints", s.joints, first, kJoints);
    check_finite(path, "commands", s.commands, first, kJoints);
    check_finite(path, "flow", s.flow, first, kPixels);
    const auto at = static_cast<std::ptrdiff_t>(first - begin);
    std::copy(s.image.begin(), s.image.end(), set.image.begin() + at * kPixels);
    std::copy(s.joints.begin(), s.joints.end(), set.joints.begin() + at * kJoints);
    std::copy(s.commands.begin(), s.commands.end(), set.commands.begin() + at * kJoints);
    std::copy(s.flow.begin(), s.flow.end(), set.flow.begin() + at * kPixels);
  }
  return set;
}

TrainData TrainData::load(const std::vector<std::vector<std::filesystem::path>>& phases,
                          const std::filesystem::path& test, Scaling scaling) {
  TrainData d;
  std::map<std::vector<std::filesystem::path>, std::shared_ptr<const SampleSet>> cache;
  for (const auto& files : phases) {
    auto& slot = cache[files];
    if (!slot) {
      SampleSet set;
      for (const auto& f : files) set.append(load_part(f, Part::Train));
      scale_inputs(set, scaling);
      slot = std::make_shared<const SampleSet>(std::move(set));
    }
    d.phases_.push_back(slot);
  }
  SampleSet t = load_part(test, Part::Test);
  scale_inputs(t, scaling);
  d.test_ = std::make_shared<const SampleSet>(std::move(t));
  return d;
}

TrainData TrainData::from_sets(std::vector<SampleSet> phases, SampleSet test, Scaling scaling) {
  TrainData d;
  for (auto& s : phases) {
    scale_inputs(s, scaling);
    d.phases_.push_back(std::make_shared<const SampleSet>(std::move(s)));
  }
  scale_inputs(test, scaling);
  d.test_ = std::make_shared<const SampleSet>(std::move(test));
  return d;
}

DataView TrainData::view() const {
  DataView v;
  for (const auto& p : phases_) v.phases.push_back(p.get());
  v.test = test_.get();
  return v;
}

std::size_t TrainData::bytes() const {
  auto size = [](const SampleSet& s) {
    return s.image.size() + 4 * (s.joints.size() + s.commands.size() + s.flow.size());
  };
  std::size_t b = size(*test_);
  std::set<const SampleSet*> seen;
  for (const auto& p : phases_)
    if (seen.insert(p.get()).second) b += size(*p);
  return b;
}

}  // namespace efference::train
