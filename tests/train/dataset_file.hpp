#pragma once
// Writes a trainer test set as a real dataset file (data::DatasetWriter).
#include <filesystem>

#include "data/dataset.hpp"
#include "train/samples.hpp"

namespace efference::train::testing {

inline void write_dataset(const std::filesystem::path& path, const SampleSet& raw,
                          std::int64_t episode_samples = 0) {
  constexpr int kHiW = 8, kHiH = 6;
  data::DatasetInfo info;
  info.scenario = "DS1";
  info.samples = raw.count;
  info.hi_width = kHiW;
  info.hi_height = kHiH;
  info.episode_samples = episode_samples;
  info.sample_period_s = 0.2;
  info.flow_scale = 52.0f;
  data::Background bg;
  bg.hi_width = kHiW;
  bg.hi_height = kHiH;
  bg.image.assign(kPixels, 0);
  bg.image_hi.assign(kHiW * kHiH, 0);
  data::Samples s;
  s.resize(raw.count, kHiW, kHiH, true);
  s.count = raw.count;
  s.hi_width = kHiW;
  s.hi_height = kHiH;
  s.image = raw.image;
  s.joints = raw.joints;
  s.commands = raw.commands;
  s.flow = raw.flow;
  std::fill(s.image_hi.begin(), s.image_hi.end(), 0);
  std::fill(s.marker_visible.begin(), s.marker_visible.end(), 0.0f);
  if (raw.has_source())
    s.source = raw.source;
  else
    std::fill(s.source.begin(), s.source.end(), 0);
  s.episode.resize(static_cast<std::size_t>(raw.count));
  for (std::int64_t i = 0; i < raw.count; ++i) {
    s.time[static_cast<std::size_t>(i)] = 0.2 * static_cast<double>(i);
    s.episode[static_cast<std::size_t>(i)] =
        episode_samples > 0 ? static_cast<std::int32_t>(i / episode_samples) : 0;
  }
  data::DatasetWriter w(path, info, bg);
  w.append(s);
  w.close();
}

}  // namespace efference::train::testing
