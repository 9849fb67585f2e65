// The [detect] table: soft = true adds soft_poisson and soft_weighted after the listed
// conditions; a soft value that is not a boolean, a soft condition or soft_scale without
// soft = true, and a scale at or below the threshold are errors naming file, line and key.
// schedules adds the time-varying weightings after them; a name that is not one, a name
// given twice, and switch_share without a switch or out of [0, 1] are errors alike.
#include <gtest/gtest.h>

#include <string>

#include "attenuate/detection_stage.hpp"
#include "core/error.hpp"

namespace efference::attenuate {
namespace {

DetectSettings parse(const std::string& detect, const std::vector<std::string>& set = {}) {
  const config::Config cfg = config::Config::parse("[detect]\n" + detect, "job.toml", set);
  DetectSettings job = read_detect_settings(cfg);
  cfg.finish();
  return job;
}

std::string error_of(const std::string& detect, const std::vector<std::string>& set = {}) {
  try {
    parse(detect, set);
  } catch (const Error& e) {  // a bad condition name is an InputError, as before
    return e.what();
  }
  return "no error";
}

std::vector<std::string> names(const DetectSettings& j) {
  std::vector<std::string> n;
  for (const Condition& c : j.conditions) n.push_back(c.name);
  return n;
}

TEST(DetectSettings, SoftIsOffByDefault) {
  const DetectSettings j = parse("");
  EXPECT_FALSE(j.soft);
  EXPECT_EQ(names(j),
            (std::vector<std::string>{"raw", "MIW", "WS0", "WS1", "WS2", "WS3", "WS4", "WS5"}));
  for (const Condition& c : j.conditions) EXPECT_FALSE(c.soft());
}

TEST(DetectSettings, SoftAddsBothSoftConditions) {
  DetectSettings j = parse("", {"detect.soft=true"});
  EXPECT_TRUE(j.soft);
  ASSERT_EQ(j.conditions.size(), 10u);
  EXPECT_EQ(j.conditions[8].name, "soft_poisson");
  EXPECT_EQ(j.conditions[8].blend, Blend::Poisson);
  EXPECT_EQ(j.conditions[9].name, "soft_weighted");
  EXPECT_EQ(j.conditions[9].blend, Blend::Weighted);
  EXPECT_FLOAT_EQ(j.conditions[9].soft_scale, kSoftScale);
  // Named ones keep their place and are not added twice; the scale reaches soft_weighted.
  j = parse("conditions = [\"raw\", \"soft_weighted\", \"MIW\"]\nsoft = true\nsoft_scale = 0.05\n");
  EXPECT_EQ(names(j), (std::vector<std::string>{"raw", "soft_weighted", "MIW", "soft_poisson"}));
  EXPECT_FLOAT_EQ(j.conditions[1].soft_scale, 0.05f);
}

TEST(DetectSettings, BadSoftValuesAreConfigErrors) {
  std::string e = error_of("soft = \"yes\"\n");
  EXPECT_NE(e.find("job.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("'detect.soft'"), std::string::npos) << e;
  EXPECT_NE(e.find("expected true or false"), std::string::npos) << e;
  e = error_of("", {"detect.soft=1"});
  EXPECT_NE(e.find("--set detect.soft=1"), std::string::npos) << e;
  EXPECT_NE(e.find("expected true or false"), std::string::npos) << e;

  e = error_of("soft_scale = 0.05\n");
  EXPECT_NE(e.find("job.toml:2: key 'detect.soft_scale'"), std::string::npos) << e;
  EXPECT_NE(e.find("needs detect.soft = true"), std::string::npos) << e;

  e = error_of("conditions = [\"raw\", \"soft_poisson\"]\n");
  EXPECT_NE(e.find("job.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("'soft_poisson', a soft condition: set detect.soft = true"), std::string::npos)
      << e;

  e = error_of("soft = true\nsoft_scale = 0.001\n");
  EXPECT_NE(e.find("job.toml:3: key 'detect.soft_scale'"), std::string::npos) << e;
  EXPECT_NE(e.find("must exceed detect.threshold"), std::string::npos) << e;
  e = error_of("soft = true\nthreshold = 0.5\n");
  EXPECT_NE(e.find("job.toml:3: key 'detect.threshold'"), std::string::npos) << e;

  e = error_of("soft = true\nsoft_scale = -1\n");
  EXPECT_NE(e.find("'detect.soft_scale'"), std::string::npos) << e;
  e = error_of("conditions = [\"soft\"]\n");
  EXPECT_NE(e.find("is not raw, MIW, WS0..WS5, soft_poisson, soft_weighted, ramp_WSa_WSb or "
                   "switch_WSa_WSb"),
            std::string::npos)
      << e;
}

TEST(DetectSettings, SchedulesAreOffByDefaultAndAddedAfterTheConditions) {
  for (const Condition& c : parse("").conditions) EXPECT_FALSE(c.schedule.has_value()) << c.name;
  const DetectSettings j =
      parse("schedules = [\"ramp_WS0_WS5\", \"switch_WS2_WS4\"]\nswitch_share = 0.2\n",
            {"detect.soft=true"});
  EXPECT_EQ(names(j), (std::vector<std::string>{"raw", "MIW", "WS0", "WS1", "WS2", "WS3", "WS4",
                                                "WS5", "soft_poisson", "soft_weighted",
                                                "ramp_WS0_WS5", "switch_WS2_WS4"}));
  ASSERT_TRUE(j.conditions[10].schedule && j.conditions[11].schedule);
  EXPECT_EQ(j.conditions[10].schedule->kind, ScheduleKind::Ramp);
  EXPECT_EQ(j.conditions[11].schedule->kind, ScheduleKind::Switch);
  EXPECT_FLOAT_EQ(j.conditions[11].schedule->switch_share, 0.2f);
  EXPECT_FLOAT_EQ(j.switch_share, 0.2f);
  // Named among the conditions, a schedule keeps its place and takes the share too.
  const DetectSettings k =
      parse("", {"detect.conditions=[\"raw\", \"switch_WS0_WS5\"]", "detect.switch_share=0.3"});
  EXPECT_EQ(names(k), (std::vector<std::string>{"raw", "switch_WS0_WS5"}));
  EXPECT_FLOAT_EQ(k.conditions[1].schedule->switch_share, 0.3f);
  EXPECT_FLOAT_EQ(parse("schedules = [\"switch_WS0_WS5\"]\n").conditions[8].schedule->switch_share,
                  kSwitchShare);
}

TEST(DetectSettings, BadSchedulesNameFileLineKeyAndWhatIsExpected) {
  std::string e = error_of("threshold = 0.001\nschedules = [\"ramp_WS0_WS9\"]\n");
  EXPECT_NE(e.find("job.toml:3: key 'detect.schedules': condition 'ramp_WS0_WS9' is not a "
                   "schedule: expected ramp_WSa_WSb, with a and b two different sets of WS0..WS5"),
            std::string::npos)
      << e;
  e = error_of("schedules = [\"WS2\"]\n");
  EXPECT_NE(e.find("job.toml:2: key 'detect.schedules': 'WS2' is not a schedule; expected "
                   "ramp_WSa_WSb or switch_WSa_WSb"),
            std::string::npos)
      << e;
  e = error_of("", {"detect.schedules=[\"ramp_WS1_WS2\", \"ramp_WS1_WS2\"]"});
  EXPECT_NE(e.find("--set detect.schedules="), std::string::npos) << e;
  EXPECT_NE(e.find("'ramp_WS1_WS2' is named twice"), std::string::npos) << e;
  e = error_of("schedules = \"ramp_WS0_WS5\"\n");
  EXPECT_NE(e.find("job.toml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("'detect.schedules'"), std::string::npos) << e;
  e = error_of("schedules = [\"ramp_WS0_WS5\"]\nswitch_share = 0.2\n");
  EXPECT_NE(e.find("job.toml:3: key 'detect.switch_share' is the switch schedules' share and "
                   "needs a switch_WSa_WSb condition"),
            std::string::npos)
      << e;
  e = error_of("schedules = [\"switch_WS0_WS5\"]\nswitch_share = 1.5\n");
  EXPECT_NE(e.find("job.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("'detect.switch_share'"), std::string::npos) << e;
}

}  // namespace
}  // namespace efference::attenuate
