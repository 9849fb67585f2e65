#include "config/config.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

using efference::ConfigError;
using efference::config::Config;

static std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, TypedGettersAndDefaults) {
  auto c = Config::parse("a = 3\n[w]\nhz = 100.0\nname = \"DS1\"\nv = [1, 2.5]\n", "x.toml");
  EXPECT_EQ(c.get_int("a", 0, 0, 10), 3);
  EXPECT_DOUBLE_EQ(c.get_double("w.hz", 1, 1, 1000), 100.0);
  EXPECT_EQ(c.get_string("w.name", "", {"DS1", "DS2"}), "DS1");
  EXPECT_EQ(c.get_doubles("w.v", {}, 2)[1], 2.5);
  EXPECT_EQ(c.get_int("missing", 7, 0, 10), 7);
  EXPECT_NO_THROW(c.finish());
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  auto c = Config::parse("a = 3\n[w]\nhzz = 100.0\n", "job.toml");
  c.get_int("a", 0, 0, 10);
  c.get_double("w.hz", 1, 1, 1000);
  const auto msg = error_of([&] { c.finish(); });
  EXPECT_NE(msg.find("job.toml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key 'w.hzz'"), std::string::npos) << msg;
}

TEST(Config, WrongTypeAndOutOfRange) {
  auto c = Config::parse("a = \"three\"\nb = 5000\n", "job.toml");
  auto m1 = error_of([&] { c.get_int("a", 0, 0, 10); });
  EXPECT_NE(m1.find("job.toml:1"), std::string::npos) << m1;
  EXPECT_NE(m1.find("expected an integer"), std::string::npos) << m1;
  auto m2 = error_of([&] { c.get_double("b", 0, 0, 1000); });
  EXPECT_NE(m2.find("job.toml:2"), std::string::npos) << m2;
  EXPECT_NE(m2.find("[0, 1000]"), std::string::npos) << m2;
}

TEST(Config, OverridesReplaceAndAreValidatedLikeTheFile) {
  auto c = Config::parse("[w]\nhz = 100\nname = \"DS1\"\n", "job.toml",
                         {"w.hz=50", "w.name=DS3", "w.extra=1"});
  EXPECT_EQ(c.get_int("w.hz", 0, 0, 1000), 50);
  EXPECT_EQ(c.get_string("w.name", ""), "DS3");
  const auto msg = error_of([&] { c.finish(); });
  EXPECT_NE(msg.find("--set w.extra=1"), std::string::npos) << msg;
  auto bad = Config::parse("[w]\nhz = 100\n", "job.toml", {"w.hz=5000"});
  const auto m2 = error_of([&] { bad.get_int("w.hz", 0, 0, 1000); });
  EXPECT_NE(m2.find("--set w.hz=5000"), std::string::npos) << m2;
  EXPECT_THROW(Config::parse("", "j.toml", {"novalue"}), ConfigError);
}

TEST(Config, SyntaxErrorNamesLine) {
  const auto msg = error_of([] { Config::parse("a = 1\nb = = 2\n", "bad.toml"); });
  EXPECT_NE(msg.find("bad.toml:2"), std::string::npos) << msg;
}

TEST(Config, CanonicalTextAndHashIncludeOverrides) {
  auto a = Config::parse("x = 1\n", "j.toml");
  auto b = Config::parse("x = 1\n", "j.toml", {"x=2"});
  EXPECT_NE(a.hash_hex(), b.hash_hex());
  EXPECT_NE(b.canonical().find("x = 2"), std::string::npos);
  EXPECT_EQ(a.hash_hex().size(), 16u);
}

TEST(Config, TableArrays) {
  auto c = Config::parse("[[phase]]\ndataset = \"DS1\"\n[[phase]]\ndataset = \"DS3\"\nbogus = 1\n",
                         "j.toml");
  auto ph = c.table_array("phase");
  ASSERT_EQ(ph.size(), 2u);
  EXPECT_EQ(ph[1].get_string("dataset", ""), "DS3");
  EXPECT_EQ(ph[0].get_string("dataset", ""), "DS1");
  const auto msg = error_of([&] { c.finish(); });
  EXPECT_NE(msg.find("phase[1].bogus"), std::string::npos) << msg;
}

// issue 13, item 8: a scalar where a table belongs used to make every key under it take its
// default (--set dataset=1 dropped the file's samples and seed).
TEST(Config, ScalarWhereATableBelongsIsRefused) {
  const auto message = [](const std::string& text, const std::vector<std::string>& sets) {
    try {
      const Config c = Config::parse(text, "s.toml", sets);
      c.get_int("dataset.samples", 25000, 1, 1000000);
      return std::string("accepted");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(message("[dataset]\nsamples = 3\n", {"dataset=1"}),
            "--set dataset=1: key 'dataset': expected a table (holding 'samples'), got 1");
  EXPECT_EQ(message("dataset = 5\n", {}),
            "s.toml:1: key 'dataset': expected a table (holding 'samples'), got 5");
  EXPECT_EQ(message("[dataset]\nsamples = 3\n", {}), "accepted");
}

TEST(Config, SetValueWithANewlineIsNotCut) {
  // Parsed as TOML it would be "3" plus a second key; it is one string, and so the wrong type.
  const Config c = Config::parse("[dataset]\nseed = 1\n", "s.toml", {"dataset.seed=3\nx = 4"});
  try {
    c.get_int("dataset.seed", 0, 0, 100);
    FAIL() << "a value with a newline was cut to its first line";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("expected an integer, got \"3\nx = 4\""),
              std::string::npos)
        << e.what();
  }
}
