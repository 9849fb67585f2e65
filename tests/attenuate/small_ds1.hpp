#pragma once
// The attenuate suites' data: a small DS1 generated once per test binary with the generator
// library. 400 samples in episodes of 100: the test part is the last episode's last 20.
#include <filesystem>
#include <string>

#include "common/scratch.hpp"
#include "config/config.hpp"
#include "generate/pipeline.hpp"
#include "train/loader.hpp"

namespace efference::attenuate {

struct SmallDs1 {
  efference::testing::TempDir dir{"efference-attenuate", "ds1"};
  std::filesystem::path file = dir.path / "ds1.h5";
  SmallDs1() {
    const std::string text =
        "[dataset]\nsamples = 400\nepisode_samples = 100\nseed = 3\n[world]\nscenario = "
        "\"DS1\"\n";
    generate::RunOptions o;
    o.threads = 2;
    o.quiet = true;
    generate::generate_dataset(generate::load_scenario(config::Config::parse(text, "small.toml")),
                               file, o);
  }
};

inline const SmallDs1& ds1() {
  static const SmallDs1 d;
  return d;
}

inline train::SampleSet scaled_test() {
  train::SampleSet t = train::load_part(ds1().file, train::Part::Test);
  train::scale_inputs(t, train::Scaling::Limits);
  return t;
}

}  // namespace efference::attenuate
