// `efference stats ...` end to end: the built binary (EFFERENCE_BINARY) on every oracle CSV
// (tests/data/stats-oracle, and ../shared/stats-oracle's extra cases where it exists),
// its JSON compared with WRS2's numbers; exit code 2 and a message on stderr for errors.
// GCC 12 reports a false -Wrestrict in std::string operator+ at -O3 (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "oracle_cases.hpp"

namespace efference::testing {
namespace {

struct CliRun {
  int code = -1;
  std::string out, err;
};

std::string quote(const std::string& s) { return "'" + s + "'"; }

CliRun run(const std::string& args) {
  const auto errf = std::filesystem::temp_directory_path() /
                    ("efference_stats_cli_" + std::to_string(::getpid()) + ".err");
  const std::string cmd = quote(EFFERENCE_BINARY) + " " + args + " 2>" + quote(errf.string());
  CliRun r;
  FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) r.out.append(buf, n);
  const int st = ::pclose(f);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(errf);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  std::filesystem::remove(errf);
  return r;
}

std::string opts(const OracleCase& c) {
  char b[64];
  std::snprintf(b, sizeof b, " --tr %.17g --format json", number(c.json.at("tr")));
  return " " + quote(c.csv.string()) + b;
}

bool has_error(const Json& section) {
  return section.contains("error") && !section.at("error").is_null();
}

#define EXPECT_REL(a, b, tol) \
  EXPECT_PRED3([](double x, double y, double t) { return close_rel(x, y, t); }, a, b, tol)

double tol_for(const OracleCase& c) {
  return mean_conditioning(c.json.at("per_group")) > 1e6 ? 1e-6 : 1e-12;
}

TEST(StatsCli, BinaryExists) { ASSERT_TRUE(std::filesystem::exists(EFFERENCE_BINARY)); }

TEST(StatsCli, T1wayOnEveryOracleCsv) {
  for (const OracleCase& c : load_oracle_cases()) {
    SCOPED_TRACE(c.name);
    const CliRun r = run("stats t1way" + opts(c));
    const Json& o = c.json.at("t1way");
    if (has_error(o)) {
      EXPECT_EQ(r.code, 2);
      EXPECT_NE(r.err.find(o.at("error").get<std::string>()), std::string::npos) << r.err;
      continue;
    }
    ASSERT_EQ(r.code, 0) << r.err;
    const Json j = Json::parse(r.out);
    const double tol = tol_for(c);
    EXPECT_REL(number(j.at("F")), number(o.at("F")), tol);
    EXPECT_EQ(number(j.at("df1")), number(o.at("df1")));
    EXPECT_REL(number(j.at("df2")), number(o.at("df2")), 1e-12);
    EXPECT_REL(number(j.at("p_value")), number(o.at("p_value_upper_tail")), tol);
  }
}

TEST(StatsCli, LinconOnEveryOracleCsv) {
  for (const OracleCase& c : load_oracle_cases()) {
    SCOPED_TRACE(c.name);
    for (const char* adjust : {"holm", "hochberg"}) {
      const CliRun r = run("stats lincon" + opts(c) + " --adjust " + adjust);
      const Json& o = c.json.at("lincon");
      if (has_error(o)) {
        EXPECT_EQ(r.code, 2);
        EXPECT_FALSE(r.err.empty());
        continue;
      }
      ASSERT_EQ(r.code, 0) << r.err;
      const Json j = Json::parse(r.out);
      const Json& want = o.at("comparisons");
      ASSERT_EQ(j.at("comparisons").size(), want.size());
      const bool mc = want.size() > 28;  // WRS2's Monte Carlo crit: CI not comparable
      const double tol = tol_for(c);
      for (std::size_t i = 0; i < want.size(); ++i) {
        const Json &x = j.at("comparisons").at(i), &e = want.at(i);
        EXPECT_EQ(x.at("group1").get<std::string>(), e.at("group1").get<std::string>());
        EXPECT_EQ(x.at("group2").get<std::string>(), e.at("group2").get<std::string>());
        EXPECT_REL(number(x.at("psihat")), number(e.at("psihat")), tol);
        EXPECT_REL(number(x.at("se")), number(e.at("se")), 1e-12);
        EXPECT_REL(number(x.at("df")), number(e.at("df")), 1e-12);
        if (!mc) {
          const double scale =
              std::abs(number(e.at("psihat"))) + number(e.at("crit")) * number(e.at("se"));
          EXPECT_LE(std::abs(number(x.at("ci_lower")) - number(e.at("ci_lower"))), tol * scale);
          EXPECT_LE(std::abs(number(x.at("ci_upper")) - number(e.at("ci_upper"))), tol * scale);
        }
        EXPECT_REL(number(x.at("p_value")), number(e.at("p_unadjusted_upper_tail")), tol);
        const double adj = std::string(adjust) == "holm" ? number(e.at("p_holm_from_upper_tail"))
                                                         : number(e.at("p_hochberg"));
        EXPECT_LE(std::abs(number(x.at("p_adjusted")) - adj), tol == 1e-12 ? 1e-14 : 1e-6);
      }
    }
  }
}

TEST(StatsCli, YuenOnEveryTwoGroupOracleCsv) {
  int n = 0;
  for (const OracleCase& c : load_oracle_cases()) {
    if (!c.json.contains("yuen")) continue;
    SCOPED_TRACE(c.name);
    ++n;
    const CliRun r = run("stats yuen" + opts(c));
    const Json& o = c.json.at("yuen");
    if (std::isnan(number(o.at("df")))) {
      EXPECT_EQ(r.code, 2);
      EXPECT_NE(r.err.find("Winsorized variance 0"), std::string::npos) << r.err;
      continue;
    }
    ASSERT_EQ(r.code, 0) << r.err;
    const Json j = Json::parse(r.out);
    const double tol = tol_for(c);
    for (const char* k : {"Tn", "diff"}) EXPECT_REL(number(j.at(k)), number(o.at(k)), tol);
    EXPECT_REL(number(j.at("df")), number(o.at("df")), 1e-12);
    EXPECT_REL(number(j.at("p_value")), number(o.at("p_value_upper_tail")), tol);
    const double scale =
        std::abs(number(o.at("diff"))) + (number(o.at("ci_upper")) - number(o.at("diff")));
    EXPECT_LE(std::abs(number(j.at("ci_lower")) - number(o.at("ci_lower"))), tol * scale);
    EXPECT_LE(std::abs(number(j.at("ci_upper")) - number(o.at("ci_upper"))), tol * scale);
  }
  EXPECT_GT(n, 0);
}

class StatsCliErrors : public ::testing::Test {
 protected:
  std::filesystem::path file(const std::string& name, const std::string& text) {
    const auto p = std::filesystem::temp_directory_path() /
                   ("efference_stats_" + std::to_string(::getpid()) + "_" + name);
    std::ofstream(p) << text;
    made_.push_back(p);
    return p;
  }
  void TearDown() override {
    for (const auto& p : made_) std::filesystem::remove(p);
  }
  std::vector<std::filesystem::path> made_;
};

TEST_F(StatsCliErrors, MalformedCsvNamesTheLine) {
  const auto p = file("bad.csv", "group,value\na,1\na,2\nb,3\nb,oops\n");
  const CliRun r = run("stats t1way " + quote(p.string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(":5: value 'oops' of group 'b' is not a number"), std::string::npos)
      << r.err;
  const auto q = file("fields.csv", "group,value\na,1,7\n");
  const CliRun r2 = run("stats lincon " + quote(q.string()));
  EXPECT_EQ(r2.code, 2);
  EXPECT_NE(r2.err.find(":2: expected 2 comma-separated fields"), std::string::npos) << r2.err;
}

TEST_F(StatsCliErrors, SmallGroupAndUsage) {
  const auto p = file("small.csv", "group,value\na,1\na,2\na,4\nb,3\n");
  const CliRun r = run("stats yuen " + quote(p.string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("group 'b' has 1 value(s)"), std::string::npos) << r.err;
  EXPECT_EQ(run("stats t1way").code, 2);
  EXPECT_EQ(run("stats lincon " + quote(p.string()) + " --adjust bonferroni").code, 2);
  EXPECT_EQ(run("stats t1way " + quote(p.string()) + " --tr 0.5").code, 2);
  EXPECT_EQ(run("stats t1way /nonexistent/x.csv").code == 0, false);
  const CliRun h = run("stats lincon --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--adjust"), std::string::npos);
}

TEST_F(StatsCliErrors, TextFormat) {
  const auto p = file("ok.csv", "group,value\na,1\na,2\na,4\na,3\nb,3\nb,5\nb,6\nb,9\n");
  const CliRun r = run("stats t1way " + quote(p.string()) + " --format text");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("F(1, "), std::string::npos) << r.out;
}

}  // namespace
}  // namespace efference::testing
