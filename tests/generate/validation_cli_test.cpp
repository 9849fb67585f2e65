// Validation gaps of issue 13, item 8, through the binary: each case is refused with exit 2
// and a message naming what is wrong (and the file where there is one).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "common/run_cli.hpp"
#include "common/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using efference::testing::run_cli;
using efference::testing::slurp;

struct Case {
  std::string args, expect;
};

TEST(Validation, RefusedWithExitTwoAndAMessage) {
  efference::testing::TempDir dir("efference-validate", "cases");
  const std::string ds1 = std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds1.toml";
  const fs::path self = dir.path / "self.toml", hex = dir.path / "hex.csv",
                 one = dir.path / "one.csv", metrics = dir.path / "m.csv";
  fs::copy_file(ds1, self);
  std::ofstream(hex) << "group,value\na,0x10\na,2\nb,3\nb,4\n";
  std::ofstream(one) << "group,value\na,1\na,2\nc,4\n";
  std::ofstream(metrics) << "experiment,phase,run,epoch,condition,metric,value\n"
                            "1,0,0,0,WS9,markers,1\n";
  const std::string x = " --out " + (dir.path / "x.h5").string() + " --samples 20";
  const Case cases[] = {
      {"generate " + ds1 + x + " --seed 9223372036854775808", "expected an integer in [0, "},
      {"generate " + self.string() + " --out " + self.string(), "is the scenario file itself"},
      {"generate " + dir.path.string() + x, "is a directory, expected a TOML file"},
      {"generate " + ds1 + x + " --set flow=1", "key 'flow': expected a table"},
      {"stats yuen " + hex.string(), "hex.csv:2: value '0x10' of group 'a' is not a number"},
      {"stats yuen " + one.string(), "one.csv: group 'c' has 1 value(s)"},
      {"stats t1way " + dir.path.string(), "is a directory, expected a file"},
      {"preview " + hex.string() + " --out p --flow-max nan", "expected a finite number"},
      {"analyse " + metrics.string() + " --out a", "m.csv:2: condition 'WS9'"},
  };
  for (const Case& c : cases) {
    const auto r = run_cli(c.args, dir.path);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_EQ(slurp(self), slurp(ds1));
  EXPECT_FALSE(fs::exists(dir.path / "x.h5"));
}

}  // namespace
