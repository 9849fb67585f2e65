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
  // The findings: exp. 1's omnibus test holds, exp. 5's is no data; the tally heads the md.
  const std::string findings = testing::slurp(t.path / "out" / "findings.csv");
  EXPECT_NE(findings.find("omnibus,\"Sec. III-A, 'In exp. 1, the Welch's test ...'\",exp 1 markers,"
                          "omnibus,"),
            std::string::npos)
      << findings;
  const std::string md = testing::slurp(t.path / "out" / "findings.md");
  EXPECT_EQ(md.find("# The paper's findings in the reproduction\n\n**126 findings: "), 0u) << md;
}

TEST(CompareCli, SequenceUsage) {
  efference::testing::TempDir t("efference-report", "seqcli");
  EXPECT_EQ(testing::run_cli("sequence a.bin b.h5", t.path).code, 2);  // no --out
  const auto k = testing::run_cli("sequence a.bin b.h5 --out o --kind sideways", t.path);
  EXPECT_EQ(k.code, 2);
  EXPECT_NE(k.err.find("--kind: expected enter, leave or both, got 'sideways'"), std::string::npos)
      << k.err;
  EXPECT_EQ(testing::run_cli("sequence a.bin b.h5 --out o --frames 1", t.path).code, 2);
  const auto m = testing::run_cli("sequence missing.bin b.h5 --out o", t.path);
  EXPECT_NE(m.code, 0);
  EXPECT_NE(m.err.find("missing.bin"), std::string::npos) << m.err;
}

// Every reproduction committed under analysis/reproduction/ (its exp*/metrics.csv, the
// sequence/frames.csv of a run where it keeps one, and the compare/ tables and report.html
// made from them) is rebuilt from them: the same bytes, so the committed tables, the findings
// among them, and the page are what the committed numbers say.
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
    for (const char* f : {"compare.md", "compare.csv", "compare.tex", "findings.md", "findings.csv",
                          "findings.tex", "report.html"})
      EXPECT_TRUE(testing::slurp(out / f) == testing::slurp(entry.path() / "compare" / f))
          << entry.path() / "compare" / f << " is not what its metrics give";
    ++checked;
  }
  EXPECT_GE(checked, 1) << "no reproduction under " << root;
}

// Each committed study's robustness tables are what its sweep's metrics give.
TEST(CompareCli, RebuildsTheCommittedStudiesRobustness) {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(EFFERENCE_SOURCE_DIR) / "analysis" / "studies";
  const std::string paper = std::string(EFFERENCE_SOURCE_DIR) + "/analysis/paper.toml";
  efference::testing::TempDir t("efference-report", "studies");
  int checked = 0;
  for (const auto& [sweep, compared] :
       {std::pair{"threshold/exp1+2+3", "threshold/compare-exp1+2+3"},
        std::pair{"replay/exp4+5", "replay/compare-exp4+5"}}) {
    const fs::path out = t.path / std::to_string(checked);
    const auto r = testing::run_cli("compare '" + (root / sweep).string() + "' --paper " + paper +
                                        " --out " + out.string() + " --no-figures",
                                    t.path);
    ASSERT_EQ(r.code, 0) << sweep << ": " << r.err;
    for (const char* f : {"robustness.md", "robustness.csv", "robustness.tex"})
      EXPECT_TRUE(testing::slurp(out / f) == testing::slurp(root / compared / f))
          << root / compared / f << " is not what its sweep's metrics give";
    ++checked;
  }
}

}  // namespace
}  // namespace efference::report
