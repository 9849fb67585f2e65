// `efference compare` as a user runs it: usage errors exit 2, a full run on a synthetic
// reproduction against analysis/paper.toml writes the side-by-side table.
#include <gtest/gtest.h>

#include "common/run_cli.hpp"
#include "common/scratch.hpp"
#include "synthetic_metrics.hpp"

namespace efference::report {
namespace {

TEST(CompareCli, UsageAndAFullRun) {
  efference::testing::TempDir t("efference-report", "cli");
  testing::write_synthetic_reproduction(t.path / "repro");
  const std::string paper = std::string(EFFERENCE_SOURCE_DIR) + "/analysis/paper.toml";
  const std::string repro = (t.path / "repro").string(), out = (t.path / "out").string();
  EXPECT_EQ(testing::run_cli("compare " + repro + " --out " + out, t.path).code, 2);
  EXPECT_EQ(testing::run_cli("compare " + repro + " --paper " + paper, t.path).code, 2);
  EXPECT_EQ(testing::run_cli(
                "compare " + repro + " --paper " + paper + " --out " + out + " --tr 0.6", t.path)
                .code,
            2);
  const auto r = testing::run_cli(
      "compare " + repro + " --paper " + paper + " --out " + out + " --no-figures", t.path);
  EXPECT_EQ(r.code, 0) << r.err;
  const std::string csv = testing::slurp(t.path / "out" / "compare.csv");
  // Exp. 1's omnibus test holds in the synthetic data; exp. 5 is not in it.
  EXPECT_NE(csv.find("markers,1,0,omnibus,F,9.652,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("markers,5,2,omnibus,p,< 0.0001,-,-,no,"), std::string::npos) << csv;
}

}  // namespace
}  // namespace efference::report
