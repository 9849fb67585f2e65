// analyse's outputs as one set: a figure that cannot be drawn is left out with a note, and a
// failure while writing leaves the previous tables and figures as they were, with no staging
// directory behind; a directory of other files is not replaced.
#include "report/output_set.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "common/mounts.hpp"
#include "common/scratch.hpp"
#include "core/error.hpp"
#include "synthetic_metrics.hpp"

namespace efference::report {
namespace {

namespace fs = std::filesystem;
using efference::testing::synthetic_metrics;

std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      m[e.path().lexically_relative(dir).string()] = efference::testing::slurp(e.path());
  return m;
}

TEST(OutputSet, AFigureWithoutFinitePointsIsSkippedNotFatal) {
  efference::testing::TempDir dir("efference-report", "set");
  const auto good = metrics::parse_csv(synthetic_metrics(), "m.csv");
  write_analysis(analyse(good, {}), good, dir.path);
  ASSERT_TRUE(fs::exists(dir.path / "figures" / "loss_exp1.png"));
  // Losses of 1.7e308 are finite, their mean over runs is not: no loss figure can be drawn.
  auto huge = good;
  for (MetricRow& r : huge)
    if (r.metric == "train_loss" || r.metric == "val_loss") r.value = 1.7e308;
  const WrittenSet w = write_analysis(analyse(huge, {}), huge, dir.path);
  EXPECT_FALSE(fs::exists(dir.path / "figures" / "loss_exp1.png"));  // not the old one either
  EXPECT_TRUE(fs::exists(dir.path / "figures" / "markers_exp1.png"));
  EXPECT_FALSE(w.tables.empty());
  for (const auto& f : w.tables) EXPECT_TRUE(fs::exists(f)) << f;
}

TEST(OutputSet, AFigureWhoseAxisWouldOverflowIsSkippedNotAHang) {
  efference::testing::TempDir dir("efference-report", "one-run");
  // One run: the mean of losses of 1.7e308 is finite, the axis around it is not.
  std::vector<MetricRow> rows;
  for (const MetricRow& r : metrics::parse_csv(synthetic_metrics(), "m.csv"))
    if (r.run == 0) rows.push_back(r);
  for (MetricRow& r : rows)
    if (r.metric == "train_loss" || r.metric == "val_loss") r.value = 1.7e308;
  const WrittenSet w = write_analysis(analyse(rows, {}), rows, dir.path);
  EXPECT_FALSE(fs::exists(dir.path / "figures" / "loss_exp1.png"));
  EXPECT_TRUE(fs::exists(dir.path / "figures" / "markers_exp1.png"));
  EXPECT_FALSE(w.tables.empty());
}

TEST(OutputSet, AFailureLeavesThePreviousSetUntouched) {
  efference::testing::TempDir dir("efference-report", "full");
  const fs::path t = dir.path / "t";
  auto m = efference::testing::Mount::tmpfs(t, "1m");
  if (!m.ok()) GTEST_SKIP() << m.why();
  const auto rows = metrics::parse_csv(synthetic_metrics(), "m.csv");
  const Analysis a = analyse(rows, {});
  const fs::path out = t / "analysis";
  write_analysis(a, rows, out);
  const auto before = contents(out);
  // Fill the disk: the next set cannot be staged.
  {
    std::ofstream fill(t / "fill", std::ios::binary);
    const std::string block(64 * 1024, 'x');
    while (fill.write(block.data(), static_cast<std::streamsize>(block.size()))) {
    }
  }
  EXPECT_THROW(write_analysis(a, rows, out), IoError);
  EXPECT_EQ(contents(out), before);
  for (const auto& e : fs::directory_iterator(t))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(OutputSet, ADirectoryOfOtherFilesIsNotReplaced) {
  efference::testing::TempDir dir("efference-report", "other");
  std::ofstream(dir.path / "notes.txt") << "mine";
  const auto rows = metrics::parse_csv(synthetic_metrics(), "m.csv");
  EXPECT_THROW(write_analysis(analyse(rows, {}), rows, dir.path), UsageError);
  EXPECT_EQ(efference::testing::slurp(dir.path / "notes.txt"), "mine");
}

}  // namespace
}  // namespace efference::report
