// `efference flow-eval`, run as a user would (EFFERENCE_BINARY): bad input exits 2 with a
// message naming the file, --help, and the JSON keys on a small file with true motion.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "common/run_cli.hpp"
#include "common/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using efference::testing::slurp;

struct TempDir : efference::testing::TempDir {
  explicit TempDir(const std::string& tag) : efference::testing::TempDir("efference-fecli", tag) {}
};

using Result = efference::testing::CliOutput;
Result efference(const std::string& args, const fs::path& dir) {
  return ::efference::testing::run_cli_output(args, dir);
}

// The 20 test samples of a 400-sample DS1 collection (one episode is simulated).
std::string generate(const fs::path& out, const fs::path& dir, const std::string& extra) {
  const std::string ds1 = std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds1.toml";
  const Result r = efference("generate " + ds1 + " --out " + out.string() +
                                 " --samples 400 --set dataset.episode_samples=20"
                                 " --set dataset.warmup_s=3 --set dataset.test_only=true"
                                 " --threads 2 --quiet" +
                                 extra,
                             dir);
  return r.code == 0 ? "" : r.err;
}

TEST(FlowEvalCli, FileWithoutTrueMotionExits2NamingTheFile) {
  TempDir dir("noft");
  const fs::path f = dir.path / "plain.h5";
  ASSERT_EQ(generate(f, dir.path, ""), "");
  const Result r = efference("flow-eval " + f.string(), dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(f.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("flow_true"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(FlowEvalCli, MissingFileBadFormatAndHelp) {
  TempDir dir("bad");
  Result r = efference("flow-eval " + (dir.path / "nope.h5").string(), dir.path);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nope.h5"), std::string::npos) << r.err;
  r = efference("flow-eval x.h5 --format xml", dir.path);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--format"), std::string::npos) << r.err;
  r = efference("flow-eval", dir.path);
  EXPECT_EQ(r.code, 2) << "a missing FILE.h5 is a usage error";
  r = efference("flow-eval --help", dir.path);
  EXPECT_EQ(r.code, 0);
  for (const char* k : {"FILE.h5", "flow_true", "--format", "--samples", "IoU", "border"})
    EXPECT_NE(r.out.find(k), std::string::npos) << "help lacks " << k << ":\n" << r.out;
}

TEST(FlowEvalCli, JsonReportOfAFileWithTrueMotion) {
  TempDir dir("json");
  const fs::path f = dir.path / "ft.h5";
  ASSERT_EQ(generate(f, dir.path, " --set dataset.flow_true=true"), "");
  const Result r = efference("flow-eval " + f.string() + " --format json --quiet", dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("command"), "flow-eval");
  EXPECT_EQ(j.at("samples"), 20);
  EXPECT_EQ(j.at("test_only"), true);
  EXPECT_EQ(j.at("stored_reproduced"), 20);
  ASSERT_EQ(j.at("estimators").size(), 3u);
  for (const auto& e : j.at("estimators"))
    for (const char* g : {"static", "arm", "ball", "all"})
      for (const char* k : {"cells", "epe", "magnitude_error", "iou", "moving_fraction"})
        EXPECT_TRUE(e.at("groups").at(g).contains(k)) << e.at("name") << " " << g << " " << k;
  const auto& b = j.at("identical_frames").at("farneback");
  EXPECT_EQ(b.at("frames"), 20);
  for (const char* k : {"right_column", "bottom_row", "interior", "column_mean"})
    EXPECT_TRUE(b.contains(k)) << k;
  // Same output twice: deterministic.
  EXPECT_EQ(efference("flow-eval " + f.string() + " --format json --quiet", dir.path).out, r.out);
  const Result text = efference("flow-eval " + f.string() + " --samples 4", dir.path);
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("test part samples [0, 4) of 20"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("identical frames"), std::string::npos) << text.out;
}

}  // namespace
