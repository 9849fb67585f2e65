// The group,value reader: order of first appearance, and errors that say where and what.
#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"
#include "stats/groups_csv.hpp"

namespace efference::stats {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_groups_csv(text, "f.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(GroupsCsv, OrderOfFirstAppearance) {
  const auto g = parse_groups_csv("group,value\nb,1\na,2\nb,3.5\r\n\na,-1e-3\n", "f.csv");
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].label, "b");
  EXPECT_EQ(g[0].values, (std::vector<double>{1, 3.5}));
  EXPECT_EQ(g[1].label, "a");
  EXPECT_EQ(g[1].values, (std::vector<double>{2, -1e-3}));
}

TEST(GroupsCsv, ErrorsNameLineAndProblem) {
  EXPECT_NE(error_of("grp,value\na,1\n").find("f.csv:1: expected the header"), std::string::npos);
  EXPECT_NE(
      error_of("group,value\na,1\na,x2\n").find("f.csv:3: value 'x2' of group 'a' is not a number"),
      std::string::npos);
  EXPECT_NE(error_of("group,value\na,1,2\n").find("f.csv:2: expected 2 comma-separated"),
            std::string::npos);
  EXPECT_NE(error_of("group,value\na\n").find("f.csv:2:"), std::string::npos);
  EXPECT_NE(error_of("group,value\n,1\n").find("f.csv:2: empty group label"), std::string::npos);
  EXPECT_NE(error_of("group,value\na,nan\n").find("not a finite number"), std::string::npos);
  EXPECT_NE(error_of("group,value\na,\n").find("not a number"), std::string::npos);
  EXPECT_NE(error_of("group,value\n").find("no data rows"), std::string::npos);
  EXPECT_NE(error_of("").find("empty file"), std::string::npos);
}

}  // namespace
}  // namespace efference::stats
