// `efference stats ...` end to end: the built binary (EFFERENCE_BINARY) on every oracle CSV,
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

#include "mini_json.hpp"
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
  std::snprintf(b, sizeof b, " --tr %.17g --format json", c.json["tr"].number());
  return " " + quote(c.csv.string()) + b;
}

bool has_error(const Json& section) { return section.has("error") && !section["error"].is_null(); }

#define EXPECT_REL(a, b, tol) \
  EXPECT_PRED3([](double x, double y, double t) { return close_rel(x, y, t); }, a, b, tol)

double tol_for(const OracleCase& c) {
  return mean_conditioning(c.json["per_group"]) > 1e6 ? 1e-6 : 1e-12;
}

TEST(StatsCli, BinaryExists) { ASSERT_TRUE(std::filesystem::exists(EFFERENCE_BINARY)); }

TEST(StatsCli, T1wayOnEveryOracleCsv) {
  for (const OracleCase& c : load_oracle_cases()) {
    SCOPED_TRACE(c.name);
    const CliRun r = run("stats t1way" + opts(c));
    const Json& o = c.json["t1way"];
    if (has_error(o)) {
      EXPECT_EQ(r.code, 2);
      EXPECT_NE(r.err.find(o["error"].str), std::string::npos) << r.err;
      continue;
    }
    ASSERT_EQ(r.code, 0) << r.err;
    const Json j = parse_json(r.out);
    const double tol = tol_for(c);
    EXPECT_REL(j["F"].number(), o["F"].number(), tol);
    EXPECT_EQ(j["df1"].number(), o["df1"].number());
    EXPECT_REL(j["df2"].number(), o["df2"].number(), 1e-12);
    EXPECT_REL(j["p_value"].number(), o["p_value_upper_tail"].number(), tol);
  }
}

TEST(StatsCli, LinconOnEveryOracleCsv) {
  for (const OracleCase& c : load_oracle_cases()) {
    SCOPED_TRACE(c.name);
    for (const char* adjust : {"holm", "hochberg"}) {
      const CliRun r = run("stats lincon" + opts(c) + " --adjust " + adjust);
      const Json& o = c.json["lincon"];
      if (has_error(o)) {
        EXPECT_EQ(r.code, 2);
        EXPECT_FALSE(r.err.empty());
        continue;
      }
      ASSERT_EQ(r.code, 0) << r.err;
      const Json j = parse_json(r.out);
      const Json& want = o["comparisons"];
      ASSERT_EQ(j["comparisons"].arr.size(), want.arr.size());
      const bool mc = want.arr.size() > 28;  // WRS2's Monte Carlo crit: CI not comparable
      const double tol = tol_for(c);
      for (std::size_t i = 0; i < want.arr.size(); ++i) {
        const Json &x = j["comparisons"][i], &e = want[i];
        EXPECT_EQ(x["group1"].str, e["group1"].str);
        EXPECT_EQ(x["group2"].str, e["group2"].str);
        EXPECT_REL(x["psihat"].number(), e["psihat"].number(), tol);
        EXPECT_REL(x["se"].number(), e["se"].number(), 1e-12);
        EXPECT_REL(x["df"].number(), e["df"].number(), 1e-12);
        if (!mc) {
          const double scale =
              std::abs(e["psihat"].number()) + e["crit"].number() * e["se"].number();
          EXPECT_LE(std::abs(x["ci_lower"].number() - e["ci_lower"].number()), tol * scale);
          EXPECT_LE(std::abs(x["ci_upper"].number() - e["ci_upper"].number()), tol * scale);
        }
        EXPECT_REL(x["p_value"].number(), e["p_unadjusted_upper_tail"].number(), tol);
        const double adj = std::string(adjust) == "holm" ? e["p_holm_from_upper_tail"].number()
                                                         : e["p_hochberg"].number();
        EXPECT_LE(std::abs(x["p_adjusted"].number() - adj), tol == 1e-12 ? 1e-14 : 1e-6);
      }
    }
  }
}

TEST(StatsCli, YuenOnEveryTwoGroupOracleCsv) {
  int n = 0;
  for (const OracleCase& c : load_oracle_cases()) {
    if (!c.json.has("yuen")) continue;
    SCOPED_TRACE(c.name);
    ++n;
    const CliRun r = run("stats yuen" + opts(c));
    const Json& o = c.json["yuen"];
    if (std::isnan(o["df"].number())) {
      EXPECT_EQ(r.code, 2);
      EXPECT_NE(r.err.find("Winsorized variance 0"), std::string::npos) << r.err;
      continue;
    }
    ASSERT_EQ(r.code, 0) << r.err;
    const Json j = parse_json(r.out);
    const double tol = tol_for(c);
    for (const char* k : {"Tn", "diff"}) EXPECT_REL(j[k].number(), o[k].number(), tol);
    EXPECT_REL(j["df"].number(), o["df"].number(), 1e-12);
    EXPECT_REL(j["p_value"].number(), o["p_value_upper_tail"].number(), tol);
    const double scale =
        std::abs(o["diff"].number()) + (o["ci_upper"].number() - o["diff"].number());
    EXPECT_LE(std::abs(j["ci_lower"].number() - o["ci_lower"].number()), tol * scale);
    EXPECT_LE(std::abs(j["ci_upper"].number() - o["ci_upper"].number()), tol * scale);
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
