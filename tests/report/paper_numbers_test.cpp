// The paper's numbers file: printed numbers and their rounding, the F tail against closed
// forms, the checks of the paper against itself (on analysis/paper.toml: exactly the
// printed values that do not follow are flagged), and the errors a bad file gets.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

#include "core/error.hpp"
#include "report/paper_check.hpp"
#include "report/paper_numbers.hpp"
#include "stats/stats.hpp"

namespace efference::report {
namespace {

const std::string kPaper = std::string(EFFERENCE_SOURCE_DIR) + "/analysis/paper.toml";

TEST(Printed, KeepsThePrintedPrecision) {
  const Printed a = parse_printed("245.343", "t");
  EXPECT_DOUBLE_EQ(a.value, 245.343);
  EXPECT_EQ(a.decimals, 3);
  EXPECT_DOUBLE_EQ(a.half_unit, 0.0005);
  EXPECT_FALSE(a.below);
  const Printed b = parse_printed("4.69e-05", "t");
  EXPECT_TRUE(b.scientific);
  EXPECT_NEAR(b.lo(), 4.685e-5, 1e-15);
  EXPECT_NEAR(b.hi(), 4.695e-5, 1e-15);
  const Printed c = parse_printed("< 0.0001", "t");
  EXPECT_TRUE(c.below);
  EXPECT_EQ(c.lo(), 0.0);
  EXPECT_DOUBLE_EQ(c.hi(), 0.0001);
  const Printed d = parse_printed("1.0", "t");
  EXPECT_DOUBLE_EQ(d.lo(), 0.95);
  EXPECT_DOUBLE_EQ(parse_printed("79", "t").half_unit, 0.5);
  for (const char* bad : {"", "abc", "1.", ".5", "1e", "0.5x", "<", "1,5", "- 1"})
    EXPECT_THROW(parse_printed(bad, "where"), InputError) << bad;
  EXPECT_EQ(format_like(4.7123e-5, b), "4.71e-05");
  EXPECT_EQ(format_like(0.57149, parse_printed("0.571", "t")), "0.571");
  EXPECT_EQ(format_like(1.4349, parse_printed("1.43", "t")), "1.43");
}

TEST(FUpperTail, ClosedForms) {
  // F(2, nu): P(X > x) = (1 + 2x/nu)^(-nu/2).
  for (double nu : {3.0, 79.0, 145.438})
    for (double x : {0.1, 1.0, 3.0, 25.0}) {
      const double want = std::pow(1.0 + 2.0 * x / nu, -nu / 2.0);
      EXPECT_NEAR(stats::f_upper_tail(x, 2.0, nu), want, 1e-13 * want + 1e-300) << nu << " " << x;
    }
  EXPECT_EQ(stats::f_upper_tail(0.0, 6, 245), 1.0);
  EXPECT_EQ(stats::f_upper_tail(-1.0, 6, 245), 1.0);
  EXPECT_EQ(stats::f_upper_tail(NAN, 6, 245), 1.0);
}

using Flag = std::tuple<std::string, int, std::string>;  // experiment, phase, what

std::set<Flag> flags_of(const PaperNumbers& n) {
  std::set<Flag> out;
  for (const PaperTest& t : n.tests) {
    const TestCheck k = check_test(t, n.alpha);
    if (!k.p.consistent) out.insert({t.experiment, t.phase, "p"});
    if (!k.claim.consistent) out.insert({t.experiment, t.phase, "claim"});
    for (std::size_t i = 0; i < k.pairs.size(); ++i)
      if (!k.pairs[i].consistent)
        out.insert({t.experiment, t.phase, t.pairs[i].a + " vs " + t.pairs[i].b});
  }
  return out;
}

TEST(PaperToml, HoldsEveryTestOfTheText) {
  const PaperNumbers n = read_paper_numbers(kPaper);
  EXPECT_EQ(n.alpha, 0.05);
  // val_loss 1-3 and 6-7; markers of exps 1, 2, 3, 6, 7 and six phases of exps 4 and 5.
  ASSERT_EQ(n.tests.size(), 19u);
  int with_p = 0, marks = 0, table3 = 0, table4 = 0, table5 = 0;
  for (const PaperTest& t : n.tests) {
    EXPECT_TRUE(t.F && t.df1 && t.df2) << t.where;
    with_p += t.p.has_value();
    for (const PaperPair& s : t.pairs) {
      if (s.mark.empty()) continue;
      ++marks;
      table3 += s.where.rfind("Table III,", 0) == 0;
      table4 += s.where.rfind("Table IV,", 0) == 0;
      table5 += s.where.rfind("Table V,", 0) == 0;
    }
  }
  EXPECT_EQ(with_p, 17);  // exp. 4's phases 4 and 5 print no p
  EXPECT_EQ(table3, 36);  // 6 phases x 6 weight sets
  EXPECT_EQ(table4, 24);  // phases 1, 2, 4, 5
  EXPECT_EQ(table5, 12);  // exps 6 and 7
  EXPECT_EQ(marks, table3 + table4 + table5);
}

TEST(PaperToml, FlagsExactlyThePrintedValuesThatDoNotFollow) {
  const PaperNumbers n = read_paper_numbers(kPaper);
  // Exp. 5 phase 2 prints F(6, 245.274) = 2.804, p < 0.0001 (it is 0.012); exp. 4 phase 0
  // prints F(6, 244.968) = 3.039, p = 0.009 (it is 0.0069). Everything else agrees.
  const std::set<Flag> want = {{"4", 0, "p"}, {"5", 2, "p"}};
  EXPECT_EQ(flags_of(n), want);
  int checked = 0;
  for (const PaperTest& t : n.tests) {
    const TestCheck k = check_test(t, n.alpha);
    checked += k.p.checked;
    if (t.experiment == "5" && t.phase == 2) {
      EXPECT_NEAR(k.p_recomputed, 0.01174, 1e-5);
      EXPECT_NE(k.p.note.find("does not follow"), std::string::npos) << k.p.note;
    }
    if (t.experiment == "4" && t.phase == 0) {
      EXPECT_NEAR(k.p_recomputed, 0.00694, 1e-5);
    }
    if (t.experiment == "4" && t.phase == 4) {
      EXPECT_TRUE(k.claim.checked);
      EXPECT_TRUE(k.claim.consistent);
    }
  }
  EXPECT_EQ(checked, 17);
}

PaperNumbers parse(const std::string& body) {
  return parse_paper_numbers("alpha = 0.05\n" + body, "t.toml");
}

TEST(PaperCheck, DisagreementsBetweenStatements) {
  const PaperNumbers n = parse(R"(
[[test]]
where = "A"
what = "markers"
experiment = "1"
F = "9.652"
df1 = "6"
df2 = "245.343"
p = "0.01"
  [[test.group]]
  where = "A"
  name = "MIW"
  M = "0.434"
  [[test.group]]
  where = "A"
  name = "WS5"
  M = "0.276"
  [[test.pair]]
  where = "text"
  a = "MIW"
  b = "WS4"
  p = "0.14"
  [[test.pair]]
  where = "table"
  a = "WS4"
  b = "MIW"
  mark = "*"
  [[test.pair]]
  where = "text"
  a = "MIW"
  b = "WS5"
  p = "0.01"
  larger = "WS5"
  [[test.pair]]
  where = "table"
  a = "MIW"
  b = "WS5"
  mark = "**"
  [[test.pair]]
  where = "table"
  a = "MIW"
  b = "WS3"
  mark = "n.s."
[[test]]
where = "B"
what = "markers"
experiment = "2"
F = "1.524"
df1 = "6"
df2 = "245.350"
significant = true
  [[test.pair]]
  where = "text"
  a = "MIW"
  b = "WS0"
  significant = true
)");
  const TestCheck a = check_test(n.tests[0], n.alpha);
  EXPECT_FALSE(a.p.consistent);  // 1.5e-09 is not 0.01
  ASSERT_EQ(a.pairs.size(), 5u);
  EXPECT_FALSE(a.pairs[0].consistent);  // p = 0.14 against '*' (order of a, b irrelevant)
  EXPECT_FALSE(a.pairs[1].consistent);
  EXPECT_NE(a.pairs[1].note.find("p = 0.14 (text)"), std::string::npos) << a.pairs[1].note;
  // p = 0.01 allows 0.0095, inside '**': they agree; but WS5's M is the smaller.
  EXPECT_FALSE(a.pairs[2].consistent);
  EXPECT_NE(a.pairs[2].note.find("M = 0.276"), std::string::npos) << a.pairs[2].note;
  EXPECT_TRUE(a.pairs[3].checked);
  EXPECT_TRUE(a.pairs[3].consistent);
  EXPECT_FALSE(a.pairs[4].checked);  // nothing else is said about MIW vs WS3
  const TestCheck b = check_test(n.tests[1], n.alpha);
  EXPECT_FALSE(b.claim.consistent);  // p = 0.17 is not significant
  // A significant post-hoc pair under an omnibus test the paper itself calls significant
  // is fine; the claim is what disagrees with the recomputation.
  EXPECT_TRUE(b.pairs[0].consistent);
  const PaperNumbers c = parse(R"(
[[test]]
where = "C"
what = "markers"
experiment = "3"
F = "0.114"
df1 = "6"
df2 = "245.677"
p = "0.99"
  [[test.pair]]
  where = "text"
  a = "MIW"
  b = "WS0"
  mark = "**"
)");
  const TestCheck k = check_test(c.tests[0], c.alpha);
  EXPECT_TRUE(k.p.consistent) << k.p.note;  // 0.9947 prints as 0.99
  EXPECT_FALSE(k.pairs[0].consistent);      // significant under a non-significant omnibus
}

TEST(PaperNumbers, BadFilesNameTheFileAndKey) {
  auto fails = [](const std::string& body, const std::string& want) {
    try {
      parse(body);
      ADD_FAILURE() << "no error for: " << body;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  };
  const std::string head =
      "[[test]]\nwhere = \"w\"\nwhat = \"markers\"\nexperiment = \"1\"\nF = \"1.0\"\n"
      "df1 = \"6\"\ndf2 = \"200\"\n";
  fails(head + "Fx = \"1\"\n", "t.toml:9");  // unknown key, with its line
  fails(head + "p = \"1.2\"\n", "in [0, 1]");
  fails(head + "p = \"abc\"\n", "not a number as printed");
  fails("[[test]]\nwhere = \"w\"\nwhat = \"markers\"\nexperiment = \"1\"\nF = \"< 2\"\n",
        "only a p");
  fails("[[test]]\nwhere = \"w\"\nwhat = \"markers\"\nexperiment = \"1\"\np = \"0.5\"\n",
        "needs its F, df1 and df2");
  fails(head +
            "[[test.pair]]\nwhere = \"w\"\na = \"MIW\"\nb = \"WS1\"\np = \"0.5\"\n"
            "mark = \"*\"\n",
        "exactly one of p, mark and significant");
  fails(head + "[[test.pair]]\nwhere = \"w\"\na = \"MIW\"\nb = \"WS9\"\nmark = \"*\"\n",
        "'WS9' is not a group of this test");
  fails(head + "[[test.pair]]\nwhere = \"w\"\na = \"MIW\"\nb = \"WS1\"\nmark = \"+\"\n",
        "expected n.s., *, ** or ***");
  fails(head +
            "[[test.pair]]\nwhere = \"w\"\na = \"MIW\"\nb = \"WS1\"\nmark = \"*\"\n"
            "larger = \"WS2\"\n",
        "must name a or b");
  fails(
      "[[test]]\nwhere = \"w\"\nwhat = \"val_loss\"\nexperiment = \"1,2\"\n[[test.group]]\n"
      "where = \"w\"\nname = \"exp3\"\n",
      "'exp3' is not a group of this test (exp1, exp2)");
  fails("[[test]]\nwhere = \"w\"\nwhat = \"loss\"\nexperiment = \"1\"\n", "\"val_loss\"");
  fails("[[test]]\nwhat = \"markers\"\nexperiment = \"1\"\n",
        "missing required key 'test[0].where'");
  fails("", "no [[test]] entries");
}

}  // namespace
}  // namespace efference::report
