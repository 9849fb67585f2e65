#include "train/loader.hpp"

#include <array>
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

// Physical ranges (datasets/SCHEMA.md, "Ranges"). Finite but absurd values (3e38 degrees,
// -1e30 flow) would otherwise train into NaN weights.
// Commands are babbling targets drawn within the joint limits. Measured joints are not held
// there: contacts push the light finger links through their stops (39 degrees at the finger
// adduction, -230 and +376 at the coupled distal joints of 1500 DS1 samples), but a hinge
// reads at most half a turn, so a joint coupled with ratio r (robot::kHingeRatio) reads at
// most 180 / r degrees either way.
constexpr float kCommandMarginDeg = 2.0f;
constexpr float kMaxFlowPixels = 64.0f;

void check_commands(const std::filesystem::path& path, const std::vector<float>& v,
                    std::int64_t first) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::size_t j = i % kJoints;
    const float lo = robot::kJointMinDeg[j], hi = robot::kJointMaxDeg[j];
    if (!(v[i] >= lo - kCommandMarginDeg && v[i] <= hi + kCommandMarginDeg))
      throw InputError(path.string() + ": /samples/commands of sample " +
                       std::to_string(first + static_cast<std::int64_t>(i / kJoints)) + ", joint " +
                       std::to_string(j) + ": " + std::to_string(v[i]) +
                       " degrees is outside the joint's limits [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "] (margin " + std::to_string(kCommandMarginDeg) + ")");
  }
}

void check_joints(const std::filesystem::path& path, const std::vector<float>& v,
                  std::int64_t first) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::size_t j = i % kJoints;
    const auto top = static_cast<float>(180.0 / robot::kHingeRatio[j]) + 0.01f;
    if (!(std::fabs(v[i]) <= top))
      throw InputError(path.string() + ": /samples/joints of sample " +
                       std::to_string(first + static_cast<std::int64_t>(i / kJoints)) + ", joint " +
                       std::to_string(j) + ": " + std::to_string(v[i]) +
                       " degrees is beyond what its hinge can read (+-" + std::to_string(top) +
                       ")");
  }
}

void check_flow_range(const std::filesystem::path& path, const std::vector<float>& v,
                      std::int64_t first, float flow_scale) {
  const float top = kMaxFlowPixels / flow_scale;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!(v[i] >= 0.0f && v[i] <= top))
      throw InputError(path.string() + ": /samples/flow of sample " +
                       std::to_string(first + static_cast<std::int64_t>(i) / kPixels) + ": " +
                       std::to_string(v[i]) + " is outside [0, " + std::to_string(top) +
                       "] (a magnitude of at most " + std::to_string(kMaxFlowPixels) +
                       " pixels, divided by flow_scale " + std::to_string(flow_scale) + ")");
}

}  // namespace

SampleSet load_part(const std::filesystem::path& path, Part part, bool with_source) {
  const data::DatasetInfo info = data::read_info(path);
  const auto [begin, end] = [&] {
    try {
      return data::part_range(info, part);
    } catch (const InputError& e) {
      throw InputError(path.string() + ": " + e.what());
    }
  }();

  SampleSet set;
  set.resize(end - begin, with_source);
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
    check_joints(path, s.joints, first);
    check_commands(path, s.commands, first);
    check_flow_range(path, s.flow, first, info.flow_scale);
    const auto at = static_cast<std::ptrdiff_t>(first - begin);
    std::copy(s.image.begin(), s.image.end(), set.image.begin() + at * kPixels);
    std::copy(s.joints.begin(), s.joints.end(), set.joints.begin() + at * kJoints);
    std::copy(s.commands.begin(), s.commands.end(), set.commands.begin() + at * kJoints);
    std::copy(s.flow.begin(), s.flow.end(), set.flow.begin() + at * kPixels);
    if (with_source) {
      check_size(path, "source", s.source, n, kPixels);
      std::copy(s.source.begin(), s.source.end(), set.source.begin() + at * kPixels);
    }
  }
  return set;
}

TrainData TrainData::load(const std::vector<std::vector<std::filesystem::path>>& phases,
                          const std::filesystem::path& test, Scaling scaling,
                          const std::vector<std::filesystem::path>& also) {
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
  const auto test_part = [&](const std::filesystem::path& f) {
    SampleSet t = load_part(f, Part::Test, true);
    scale_inputs(t, scaling);
    return std::make_shared<const SampleSet>(std::move(t));
  };
  d.test_ = test_part(test);
  for (const auto& f : also) d.also_.push_back(test_part(f));
  return d;
}

TrainData TrainData::from_sets(std::vector<SampleSet> phases, SampleSet test, Scaling scaling,
                               std::vector<SampleSet> also) {
  TrainData d;
  for (auto& s : phases) {
    scale_inputs(s, scaling);
    d.phases_.push_back(std::make_shared<const SampleSet>(std::move(s)));
  }
  scale_inputs(test, scaling);
  d.test_ = std::make_shared<const SampleSet>(std::move(test));
  for (auto& s : also) {
    scale_inputs(s, scaling);
    d.also_.push_back(std::make_shared<const SampleSet>(std::move(s)));
  }
  return d;
}

DataView TrainData::view() const {
  DataView v;
  for (const auto& p : phases_) v.phases.push_back(p.get());
  v.test = test_.get();
  for (const auto& t : also_) v.also_tests.push_back(t.get());
  return v;
}

std::size_t TrainData::bytes() const {
  auto size = [](const SampleSet& s) {
    return s.image.size() + s.source.size() +
           4 * (s.joints.size() + s.commands.size() + s.flow.size());
  };
  std::size_t b = size(*test_);
  for (const auto& t : also_) b += size(*t);
  std::set<const SampleSet*> seen;
  for (const auto& p : phases_)
    if (seen.insert(p.get()).second) b += size(*p);
  return b;
}

}  // namespace efference::train
