#include "metrics/metrics.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace efference::metrics {
namespace {

TEST(Metrics, FormatThenParseKeepsEveryField) {
  const std::vector<MetricRow> rows = {{"1", 0, 2, 3, "-", "val_loss", 0.125},
                                       {"10", 1, 0, 0, "WS5", "markers", 7}};
  const std::string text = format_csv(rows);
  EXPECT_EQ(text.substr(0, text.find('\n')), "experiment,phase,run,epoch,condition,metric,value");
  EXPECT_EQ(text, header() + "\n1,0,2,3,-,val_loss,0.125\n10,1,0,0,WS5,markers,7\n");
  const auto back = parse_csv(text, "t");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].experiment, "10");
  EXPECT_EQ(back[1].phase, 1);
  EXPECT_EQ(back[1].condition, "WS5");
  EXPECT_EQ(back[0].value, 0.125);
}

TEST(Metrics, ConditionNamesAreThePapers) {
  EXPECT_EQ(condition_names(),
            (std::vector<std::string>{"raw", "MIW", "WS0", "WS1", "WS2", "WS3", "WS4", "WS5"}));
  EXPECT_EQ(attenuated_conditions().front(), "MIW");
  EXPECT_EQ(attenuated_conditions().size(), condition_names().size() - 1);
}

TEST(Metrics, SoftConditionsAreReadBesideThePapers) {
  EXPECT_EQ(soft_condition_names(), (std::vector<std::string>{"soft_poisson", "soft_weighted"}));
  EXPECT_TRUE(known_condition("soft_weighted"));
  EXPECT_TRUE(known_condition("WS5"));
  EXPECT_FALSE(known_condition("soft"));
  const auto rows = parse_csv(header() + "\n1,0,0,0,soft_poisson,markers,7.5\n", "t");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].condition, "soft_poisson");
  // Not among the paper's conditions, whose tests and figures stay as they were.
  for (const auto& c : condition_names()) EXPECT_EQ(c.find("soft"), std::string::npos);
}

TEST(Metrics, ScheduleConditionsAreReadBesideThePapers) {
  const auto rows = parse_csv(header() +
                                  "\n1,0,0,0,ramp_WS0_WS5,markers,7.5\n"
                                  "1,0,0,0,switch_WS2_WS4,val_main,0.001\n",
                              "t");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].condition, "ramp_WS0_WS5");
  EXPECT_EQ(rows[1].condition, "switch_WS2_WS4");
  const auto s = parse_schedule_name("switch_WS2_WS4");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->kind, kSwitch);
  EXPECT_EQ(s->first, 2);
  EXPECT_EQ(s->second, 4);
  EXPECT_EQ(schedule_name(*s), "switch_WS2_WS4");
  for (const char* bad :
       {"ramp_WS3_WS3", "ramp_WS0_WS6", "ramp-WS0-WS5", "ramp_WS0_WS5_", "RAMP_WS0_WS5"})
    EXPECT_FALSE(parse_schedule_name(bad).has_value()) << bad;
  try {
    parse_csv(header() + "\n1,0,0,0,ramp_WS0_WS7,markers,1\n", "m.csv");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ramp_WSa_WSb, switch_WSa_WSb or -"), std::string::npos)
        << e.what();
  }
}

TEST(Metrics, ParseRejectsWhatAnalyseWouldMisread) {
  const std::string h = header() + "\n";
  EXPECT_THROW(parse_csv(h + "1,0,0,0,WS6,markers,1\n", "t"), InputError);
  EXPECT_THROW(parse_csv(h + "1,0,0,0,soft,markers,1\n", "t"), InputError);
  EXPECT_THROW(parse_csv(h + "1,0,0,0,soft_poisson,val_loss,1\n", "t"), InputError);
  EXPECT_THROW(parse_csv(h + "1,0,0,0,-,markrs,1\n", "t"), InputError);
  EXPECT_THROW(parse_csv(h + "1,0,0,0,-,markers,1\n", "t"), InputError);
  EXPECT_THROW(parse_csv(h + "1,0,0,0,raw,val_loss,1\n", "t"), InputError);
  EXPECT_THROW(parse_csv(h + "1,0,0,0,-,val_loss,0x10\n", "t"), InputError);
  EXPECT_THROW(parse_csv(h + "1,0,0,0,-,val_loss,1\n1,0,0,0,-,val_loss,2\n", "t"), InputError);
  EXPECT_THROW(parse_csv("experiment,phase\n", "t"), InputError);
  EXPECT_THROW(parse_csv("", "t"), InputError);
}

TEST(Metrics, DeadRunsAreThoseEndingAPhaseWithNoActivePixel) {
  std::vector<MetricRow> rows;
  auto active = [&](const char* e, int phase, int run, int epoch, double v) {
    rows.push_back({e, phase, run, epoch, "-", "main_active", v});
  };
  active("2", 0, 0, 0, 0.0);
  active("2", 0, 0, 1, 0.3);  // revived: alive
  active("10", 0, 1, 0, 0.2);
  active("10", 0, 1, 1, 0.0);
  active("2", 1, 3, 0, 0.0);
  active("2", 1, 3, 1, 0.0);
  const auto dead = dead_runs(rows);
  ASSERT_EQ(dead.size(), 2u);
  EXPECT_EQ(dead[0].experiment, "2");  // numeric order: 2 before 10
  EXPECT_EQ(dead[0].phase, 1);
  EXPECT_EQ(dead[0].dead_epochs, 2);
  EXPECT_EQ(dead[1].experiment, "10");
  EXPECT_EQ(dead[1].dead_epochs, 1);
  EXPECT_EQ(dead[1].epochs, 2);
  EXPECT_EQ(last_value(rows, "main_active", -1), 0.0);
  EXPECT_EQ(last_value(rows, "val_loss", -1), -1);
}

TEST(Metrics, AByteOrderMarkBeforeTheHeaderIsNamed) {
  const std::string text =
      "\xEF\xBB\xBF"
      "experiment,phase,run,epoch,condition,metric,value\n1,0,0,0,-,val_loss,1\n";
  try {
    parse_csv(text, "m.csv");
    ADD_FAILURE() << "a header with a BOM passed";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("got '<UTF-8 BOM>experiment,"), std::string::npos) << what;
    EXPECT_NE(what.find("byte order mark"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace efference::metrics
