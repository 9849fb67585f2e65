// The generate, preview and bench generate commands, run as a user would (EFFERENCE_BINARY).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "common/run_cli.hpp"
#include "common/scratch.hpp"

namespace {

namespace fs = std::filesystem;

struct TempDir : efference::testing::TempDir {
  explicit TempDir(const std::string& tag) : efference::testing::TempDir("efference-cli", tag) {}
};
using efference::testing::slurp;

using Result = efference::testing::CliOutput;
Result efference(const std::string& args, const fs::path& dir) {
  return ::efference::testing::run_cli_output(args, dir);
}

const std::string kSmall = " --samples 40 --set dataset.episode_samples=20 --quiet";

void expect_bad_input(const std::string& toml_text, const std::string& extra,
                      const std::string& key) {
  TempDir dir("bad");
  const fs::path toml = dir.path / "scenario.toml";
  std::ofstream(toml) << toml_text;
  const fs::path out = dir.path / "out.h5";
  const Result r =
      efference("generate " + toml.string() + " --out " + out.string() + kSmall + extra, dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  if (extra.find("--set") == std::string::npos) {
    EXPECT_NE(r.err.find(toml.string()), std::string::npos) << "message lacks the file: " << r.err;
  }
  EXPECT_NE(r.err.find(key), std::string::npos) << "message lacks the key " << key << ": " << r.err;
  EXPECT_FALSE(fs::exists(out));
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path)) ++n;
  EXPECT_EQ(n, 1) << "something besides the scenario file was written";
}

TEST(GenerateCli, UnknownKey) {
  expect_bad_input("[dataset]\nepisode_lenght = 20\n[world]\nscenario = \"DS1\"\n", "",
                   "dataset.episode_lenght");
}
TEST(GenerateCli, WrongType) {
  expect_bad_input("[flow]\nscale = \"big\"\n[world]\nscenario = \"DS1\"\n", "", "flow.scale");
}
TEST(GenerateCli, OutOfRange) {
  expect_bad_input("[dataset]\ndeflate_level = 12\n[world]\nscenario = \"DS1\"\n", "",
                   "dataset.deflate_level");
}
TEST(GenerateCli, UnknownKeyInSet) {
  expect_bad_input("[world]\nscenario = \"DS1\"\n", " --set flow.skale=3", "flow.skale");
}

TEST(GenerateCli, UnwritableOutputPath) {
  TempDir dir("unw");
  const std::string ds1 = std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds1.toml";
  const fs::path out = dir.path / "no" / "such" / "dir" / "x.h5";
  const Result r = efference("generate " + ds1 + " --out " + out.string() + kSmall, dir.path);
  EXPECT_EQ(r.code, 74) << r.err;
  EXPECT_NE(r.err.find(out.string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path / "no"));
}

TEST(GenerateCli, SameBytesForOneAndTwoThreadsThenPreview) {
  TempDir dir("det");
  const std::string ds3 = std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds3.toml";
  const fs::path a = dir.path / "a.h5", b = dir.path / "b.h5";
  Result r =
      efference("generate " + ds3 + " --out " + a.string() + " --threads 1" + kSmall, dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  r = efference("generate " + ds3 + " --out " + b.string() + " --threads 2" + kSmall, dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(std::system(("cmp -s " + a.string() + " " + b.string()).c_str()), 0)
      << "1 and 2 threads gave different files";

  r = efference(
      "preview " + a.string() + " --out " + (dir.path / "png").string() + " --first 3 --count 2",
      dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* name : {"sample_000003.png", "sample_000004.png"}) {
    const std::string png = slurp(dir.path / "png" / name);
    ASSERT_GT(png.size(), 8u) << name;
    EXPECT_EQ(png.substr(1, 3), "PNG") << name;
  }
  EXPECT_FALSE(fs::exists(dir.path / "png" / "sample_000005.png"));
  r = efference("preview " + a.string() + " --out " + (dir.path / "png").string() + " --first 40",
                dir.path);
  EXPECT_EQ(r.code, 2) << "a first sample past the end must be refused";
}

TEST(GenerateCli, KilledRunLeavesNoCompleteLookingFileAndRerunRestarts) {
  TempDir dir("kill");
  const std::string ds1 = std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds1.toml";
  const fs::path out = dir.path / "d.h5";
  const std::string cmd = "timeout -s KILL 1.5 " + std::string(EFFERENCE_BINARY) + " generate " +
                          ds1 + " --out " + out.string() + " --samples 100000 --quiet";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 137) << "the run was not killed: " << rc;
  EXPECT_FALSE(fs::exists(out));
  const Result r = efference("generate " + ds1 + " --out " + out.string() + kSmall, dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
}

TEST(GenerateCli, HelpSaysRestart) {
  TempDir dir("help");
  const Result r = efference("generate --help", dir.path);
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("restarts"), std::string::npos) << r.out;
}

TEST(BenchGenerateCli, JsonHasThePerStageRates) {
  TempDir dir("bench");
  const Result r = efference("bench generate --threads 2 --samples 20 --format json", dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("threads"), 2);
  EXPECT_EQ(j.at("samples"), 60);  // DS1, DS2, DS3
  EXPECT_EQ(j.at("scenarios"), "DS1,DS2,DS3");
  for (const char* k :
       {"samples_per_s", "sim_samples_per_s", "render_samples_per_s", "flow_samples_per_s"})
    EXPECT_GT(j.at(k).get<double>(), 0) << k << " in " << r.out;
  // Stages short enough that a timer may read 0 s report a rate of 0.
  for (const char* k : {"label_samples_per_s", "write_samples_per_s"})
    EXPECT_TRUE(j.at(k).is_number()) << k << " in " << r.out;
}

}  // namespace
