#include <gtest/gtest.h>

#include "config/config.hpp"
#include "core/error.hpp"
#include "generate/scenario.hpp"

namespace efference::generate {
namespace {

Scenario job_from(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return load_scenario(config::Config::parse(text, "job.toml", overrides));
}

void expect_config_error(const std::string& text, const std::vector<std::string>& overrides,
                         const std::vector<std::string>& needles) {
  try {
    job_from(text, overrides);
    FAIL() << "accepted:\n" << text;
  } catch (const ConfigError& e) {
    for (const auto& n : needles)
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " lacks " << n;
  }
}

TEST(Scenario, ShippedScenarioFilesLoad) {
  for (int s = 1; s <= 3; ++s) {
    const auto path =
        std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds" + std::to_string(s) + ".toml";
    const Scenario j = load_scenario(config::Config::load(path));
    EXPECT_EQ(sim::to_string(j.world.scenario), "DS" + std::to_string(s));
    EXPECT_EQ(j.dataset.samples, 25000);
    EXPECT_EQ(j.flow_scale, 52.0f);
    EXPECT_EQ(j.farneback.winsize, 5);
    EXPECT_EQ(j.farneback.poly_sigma, 0.9);
    EXPECT_EQ(j.hash.size(), 16u);
  }
}

TEST(Scenario, OverridesApplyAndChangeTheHash) {
  const std::string text = "[dataset]\nsamples = 100\n[world]\nscenario = \"DS2\"\n";
  const Scenario a = job_from(text);
  const Scenario b = job_from(text, {"dataset.samples=60", "flow.scale=26"});
  EXPECT_EQ(a.dataset.samples, 100);
  EXPECT_EQ(b.dataset.samples, 60);
  EXPECT_EQ(b.flow_scale, 26.0f);
  EXPECT_NE(a.hash, b.hash);
  EXPECT_NE(b.canonical.find("60"), std::string::npos);
}

TEST(Scenario, BadInputNamesFileAndKey) {
  expect_config_error("[dataset]\nsampels = 10\n", {}, {"job.toml", "dataset.sampels"});
  expect_config_error("[dataset]\nsamples = \"many\"\n", {}, {"job.toml", "dataset.samples"});
  expect_config_error("[dataset]\nsamples = 0\n", {}, {"job.toml", "dataset.samples"});
  expect_config_error("[flow]\nscale = -1.0\n", {}, {"job.toml", "flow.scale"});
  expect_config_error("[flow]\nwinsize = 1\n", {}, {"flow.winsize"});
  expect_config_error("[world]\nscenario = \"DS4\"\n", {}, {"world.scenario"});
  expect_config_error("", {"dataset.episode_samples=0"}, {"dataset.episode_samples"});
  expect_config_error("", {"flow.nope=1"}, {"flow.nope"});
}

TEST(Scenario, EpisodePlanCoversEverySampleOnce) {
  DatasetParams d;
  d.samples = 61;
  d.episode_samples = 20;
  ASSERT_EQ(num_episodes(d), 4);
  std::int64_t next = 0;
  for (std::int64_t e = 0; e < 4; ++e) {
    const Episode ep = episode(d, e);
    EXPECT_EQ(ep.first, next);
    next += ep.count;
  }
  EXPECT_EQ(next, 61);
  EXPECT_EQ(episode(d, 3).count, 1);
}

}  // namespace
}  // namespace efference::generate
