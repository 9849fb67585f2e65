#pragma once
// Synthetic datasets for the writer/reader tests: every value derives from (seed, sample),
// so any block split of the same range holds the same numbers.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/rng.hpp"
#include "data/dataset.hpp"

#include "common/scratch.hpp"

namespace efference::data::testing {

inline Samples make_samples(std::int64_t first, std::int64_t n, int w, int h,
                            std::uint64_t seed = 7) {
  Samples s;
  s.resize(n, w, h);
  const std::size_t px = kImage * kImage, hpx = static_cast<std::size_t>(w) * h;
  for (std::int64_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::uint64_t>(first + k);
    const auto uk = static_cast<std::size_t>(k);
    Rng r(seed, "sample", {i});
    for (std::size_t p = 0; p < px; ++p) {
      s.image[uk * px + p] = static_cast<std::uint8_t>(r.below(256));
      s.flow[uk * px + p] = static_cast<float>(r.uniform());
      s.source[uk * px + p] = static_cast<std::uint8_t>(r.below(3));
    }
    for (std::size_t p = 0; p < hpx; ++p)
      s.image_hi[uk * hpx + p] = static_cast<std::uint8_t>((p * 7 + i * 3) % 251);
    for (int j = 0; j < kJoints; ++j) {
      s.joints[uk * kJoints + j] = static_cast<float>(r.uniform(-90, 90));
      s.commands[uk * kJoints + j] = static_cast<float>(r.uniform(-90, 90));
    }
    for (int m = 0; m < kMarkers; ++m)
      s.marker_visible[uk * kMarkers + m] = static_cast<float>(r.uniform());
    s.time[uk] = 0.2 * static_cast<double>(i);
    s.episode[uk] = static_cast<std::int32_t>(i / 10);
  }
  return s;
}

// The version-2 true-motion fields for make_samples(first, ...): every 7th cell invalid
// (motion 0), the rest a motion derived from (seed, sample, cell).
inline void add_flow_true(Samples& s, std::int64_t first, std::uint64_t seed = 7) {
  const std::size_t px = kImage * kImage;
  s.flow_true.assign(static_cast<std::size_t>(s.count) * px * 2, 0.0f);
  s.flow_true_valid.assign(static_cast<std::size_t>(s.count) * px, 0);
  for (std::int64_t k = 0; k < s.count; ++k) {
    Rng r(seed, "flow_true", {static_cast<std::uint64_t>(first + k)});
    for (std::size_t p = 0; p < px; ++p) {
      const std::size_t c = static_cast<std::size_t>(k) * px + p;
      if ((c + static_cast<std::size_t>(first) * px) % 7 == 0) continue;
      s.flow_true_valid[c] = 1;
      s.flow_true[2 * c] = static_cast<float>(r.uniform(-3, 3));
      s.flow_true[2 * c + 1] = static_cast<float>(r.uniform(-3, 3));
    }
  }
}

inline Background make_background(int w, int h) {
  Background b;
  b.hi_width = w;
  b.hi_height = h;
  b.image.resize(kImage * kImage);
  b.image_hi.resize(static_cast<std::size_t>(w) * h);
  for (std::size_t p = 0; p < b.image.size(); ++p) b.image[p] = static_cast<std::uint8_t>(p % 200);
  for (std::size_t p = 0; p < b.image_hi.size(); ++p)
    b.image_hi[p] = static_cast<std::uint8_t>((p * 13) % 256);
  return b;
}

inline DatasetInfo make_info(int w, int h) {
  DatasetInfo info;
  info.scenario = "DS2";
  info.seed = 12345678901234ULL;
  info.config = "[dataset]\nsamples = 37\n";
  info.config_hash = "0123456789abcdef";
  info.efference_version = "0.1.0+test";
  info.library_versions = "test";
  info.hi_width = w;
  info.hi_height = h;
  info.episode_samples = 10;
  info.sample_period_s = 0.2;
  info.flow_scale = 52.0f;
  return info;
}

// A fresh directory under the build's temp area, removed by the destructor.
struct TempDir : efference::testing::TempDir {
  explicit TempDir(const std::string& tag) : efference::testing::TempDir("efference", tag) {}
};
using efference::testing::slurp;

inline int count_entries(const std::filesystem::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

}  // namespace efference::data::testing
