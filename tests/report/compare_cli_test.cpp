// `efference compare` as a user runs it: usage errors exit 2, a full run on a synthetic
// reproduction against analysis/paper.toml writes the side-by-side table.
#include <gtest/gtest.h>

#include <filesystem>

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

// Every reproduction committed under analysis/reproduction/ (its exp*/metrics.csv and the
// compare/ tables made from them) is rebuilt from its metrics: the same bytes, so the
// committed tables are what the committed numbers say.
TEST(CompareCli, RebuildsTheCommittedReproductions) {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(EFFERENCE_SOURCE_DIR) / "analysis" / "reproduction";
  const std::string paper = std::string(EFFERENCE_SOURCE_DIR) + "/analysis/paper.toml";
  efference::testing::TempDir t("efference-report", "repro");
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(root)) {
    if (!fs::is_directory(entry.path() / "compare")) continue;
    const fs::path out = t.path / entry.path().filename();
    const auto r = testing::run_cli("compare " + entry.path().string() + " --paper " + paper +
                                        " --out " + out.string() + " --no-figures",
                                    t.path);
    ASSERT_EQ(r.code, 0) << entry.path() << ": " << r.err;
    for (const char* f : {"compare.md", "compare.csv", "compare.tex"})
      EXPECT_TRUE(testing::slurp(out / f) == testing::slurp(entry.path() / "compare" / f))
          << entry.path() / "compare" / f << " is not what its metrics give";
    ++checked;
  }
  EXPECT_GE(checked, 1) << "no reproduction under " << root;
}

}  // namespace
}  // namespace efference::report
