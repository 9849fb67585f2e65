// `efference train` with a [detect] table, run as a user would (EFFERENCE_BINARY): markers
// rows for every condition, run and epoch; the same metrics for 1 and 2 threads and after a
// resume of finished runs; the progress line counting detection; `bench detect` with a
// run's checkpoint and with its own training; bad conditions named with file and line.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include "common/run_cli.hpp"
#include "common/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using efference::testing::slurp;

using Result = efference::testing::CliResult;
using efference::testing::run_cli;

struct Fixture {
  efference::testing::TempDir dir{"efference-detect-cli", "train"};
  fs::path data = dir.path / "ds1.h5";
  fs::path job = dir.path / "job.toml";
  Fixture() {
    const Result g =
        run_cli("generate " + std::string(EFFERENCE_SOURCE_DIR) + "/datasets/ds1.toml --out " +
                    data.string() + " --samples 400 --set dataset.episode_samples=100 --quiet",
                dir.path);
    EXPECT_EQ(g.code, 0) << g.err;
    std::ofstream(job) << "[train]\nexperiment = 1\nphases = [\"" << data.string()
                       << "\"]\ntest = \"" << data.string()
                       << "\"\nepochs = 2\n\n[detect]\nthreshold = 0.001\n";
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// condition -> values of the `markers` rows, in file order.
std::map<std::string, std::vector<std::string>> markers(const std::string& csv) {
  std::map<std::string, std::vector<std::string>> out;
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() == 7 && f[5] == "markers") out[f[4]].push_back(f[6]);
  }
  return out;
}

TEST(TrainDetect, MarkersRowsForEveryConditionRunAndEpoch) {
  const Fixture& fx = fixture();
  const fs::path out = fx.dir.path / "a";
  const Result r = run_cli(
      "train " + fx.job.string() + " --out " + out.string() + " --reps 2 --threads 2", fx.dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("detect: 8 conditions after every epoch on 20 test images"),
            std::string::npos)
      << r.err;
  const std::string csv = slurp(out / "metrics.csv");
  const auto m = markers(csv);
  ASSERT_EQ(m.size(), 8u) << csv;
  for (const auto& [cond, values] : m) EXPECT_EQ(values.size(), 4u) << cond;  // 2 runs x 2
  // The raw count depends on the test images only.
  for (const auto& v : m.at("raw")) EXPECT_EQ(v, m.at("raw").front());
  EXPECT_GT(std::stod(m.at("raw").front()), 0.0);

  // One thread: the same bytes. Resuming the finished runs: the same bytes again.
  const fs::path one = fx.dir.path / "b";
  ASSERT_EQ(run_cli("train " + fx.job.string() + " --out " + one.string() +
                        " --reps 2 --threads 1 --quiet",
                    fx.dir.path)
                .code,
            0);
  EXPECT_EQ(slurp(one / "metrics.csv"), csv);
  ASSERT_EQ(run_cli("train " + fx.job.string() + " --out " + one.string() +
                        " --reps 2 --threads 2 --resume --quiet",
                    fx.dir.path)
                .code,
            0);
  EXPECT_EQ(slurp(one / "metrics.csv"), csv);
}

// The last progress line's "done/total": the total a job counts, and whether it got there.
std::pair<long, long> final_progress(const std::string& err) {
  const std::string key = "train exp 1: ";
  const std::size_t at = err.rfind(key);
  if (at == std::string::npos) return {-1, -1};
  long done = -1, total = -1;
  std::sscanf(err.c_str() + at + key.size(), "%ld/%ld", &done, &total);
  return {done, total};
}

TEST(TrainDetect, ProgressCountsDetection) {
  const Fixture& fx = fixture();
  // 380 training samples (the last 20 are the test part), 2 epochs, 2 runs.
  constexpr long trained = 380 * 2 * 2;
  const fs::path plain_job = fx.dir.path / "plain.toml";
  const std::string text = slurp(fx.job);
  std::ofstream(plain_job) << text.substr(0, text.find("[detect]"));
  const Result plain = run_cli(
      "train " + plain_job.string() + " --out " + (fx.dir.path / "p").string() + " --reps 2",
      fx.dir.path);
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_EQ(final_progress(plain.err), std::make_pair(trained, trained)) << plain.err;
  const Result r =
      run_cli("train " + fx.job.string() + " --out " + (fx.dir.path / "d").string() + " --reps 2",
              fx.dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto [done, total] = final_progress(r.err);
  EXPECT_EQ(done, total) << r.err;
  // Every epoch of every run adds its detection, the same amount.
  EXPECT_GT(total, trained) << r.err;
  EXPECT_EQ((total - trained) % 4, 0) << r.err;
}

// `efference bench detect ... --format json`: its stdout (run_cli discards stdout).
std::string bench_json(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "bench.json", err = dir / "bench.err";
  const std::string cmd = std::string(EFFERENCE_BINARY) + " bench detect " + args +
                          " --format json > " + out.string() + " 2> " + err.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(err);
  return slurp(out);
}

TEST(TrainDetect, BenchDetectAgreesWithWholeImages) {
  const Fixture& fx = fixture();
  const fs::path out = fx.dir.path / "bench-run";
  ASSERT_EQ(
      run_cli("train " + fx.job.string() + " --out " + out.string() + " --quiet", fx.dir.path).code,
      0);
  const std::string ckpt = (out / "exp1" / "run00" / "checkpoint.bin").string();
  const std::string given = bench_json(fx.data.string() + " --model " + ckpt, fx.dir.path);
  EXPECT_NE(given.find("\"images\":20,"), std::string::npos) << given;
  EXPECT_NE(given.find("\"source\":\"" + ckpt + "\",\"variant\":\"paper\""), std::string::npos)
      << given;
  EXPECT_NE(given.find("\"board_crops\":{\"path\":\"board-crops\""), std::string::npos) << given;
  EXPECT_NE(given.find("\"agreement\":1.000000,"), std::string::npos) << given;
  // Its own model: one epoch, as-coded, whatever its output.
  const std::string own =
      bench_json(fx.data.string() + " --train-epochs 1 --alive 0:1 --threads 2", fx.dir.path);
  EXPECT_NE(own.find("\"variant\":\"as-coded\",\"scaling\":\"limits\",\"epochs\":1,"),
            std::string::npos)
      << own;
  EXPECT_NE(own.find("\"agreement\":1.000000,"), std::string::npos) << own;
  EXPECT_NE(own.find("\"speedup\":"), std::string::npos) << own;
  // --soft: the soft conditions agree too, and their solves are reported.
  const std::string soft =
      bench_json(fx.data.string() + " --model " + ckpt + " --soft", fx.dir.path);
  EXPECT_NE(soft.find("\"soft_poisson\",\"soft_weighted\"]"), std::string::npos) << soft;
  EXPECT_NE(soft.find("\"agreement\":1.000000,"), std::string::npos) << soft;
  EXPECT_NE(soft.find("\"soft\":{\"regions_whole\":"), std::string::npos) << soft;
  EXPECT_NE(soft.find("\"regions_board_crops\":"), std::string::npos) << soft;
  EXPECT_EQ(given.find("\"soft\":"), std::string::npos) << given;
}

TEST(TrainDetect, SlicesMergeToTheBytesOfOneCall) {
  const Fixture& fx = fixture();
  const fs::path whole = fx.dir.path / "whole", sliced = fx.dir.path / "sliced";
  const std::string job = "train " + fx.job.string() + " --reps 2 --quiet --out ";
  ASSERT_EQ(run_cli(job + whole.string(), fx.dir.path).code, 0);
  ASSERT_EQ(run_cli(job + sliced.string() + " --runs 1", fx.dir.path).code, 0);
  EXPECT_FALSE(fs::exists(sliced / "metrics.csv"));
  const Result early = run_cli(job + sliced.string() + " --merge", fx.dir.path);
  EXPECT_EQ(early.code, 2);
  EXPECT_NE(early.err.find("run00/checkpoint.bin: missing"), std::string::npos) << early.err;
  ASSERT_EQ(run_cli(job + sliced.string() + " --runs 0:1", fx.dir.path).code, 0);
  ASSERT_EQ(run_cli(job + sliced.string() + " --merge", fx.dir.path).code, 0);
  EXPECT_EQ(slurp(sliced / "metrics.csv"), slurp(whole / "metrics.csv"));
  EXPECT_EQ(run_cli(job + sliced.string() + " --runs 2:1", fx.dir.path).code, 2);
}

TEST(TrainDetect, BadConditionNamesFileAndLine) {
  const Fixture& fx = fixture();
  const fs::path job = fx.dir.path / "bad.toml";
  std::ofstream(job) << slurp(fx.job) << "conditions = [\"raw\", \"WS9\"]\n";
  const fs::path out = fx.dir.path / "bad";
  const Result r = run_cli("train " + job.string() + " --out " + out.string(), fx.dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(job.string() + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("condition 'WS9'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "metrics.csv"));
}

}  // namespace

// `--set detect.soft=true`: the two soft conditions' rows, the same bytes for 1 and 2
// threads; a value that is not a boolean is a configuration error naming the override.
TEST(TrainDetect, SoftConditionsThroughSetAndTheirThreadCount) {
  const Fixture& fx = fixture();
  // threshold 0.02: patches rather than whole frames on this short run (fast solves).
  const std::string job =
      "train " + fx.job.string() +
      " --set detect.soft=true --set detect.threshold=0.02 --set detect.soft_scale=0.03 "
      "--reps 1 --out ";
  const fs::path two = fx.dir.path / "soft2", one = fx.dir.path / "soft1";
  const Result r = run_cli(job + two.string() + " --threads 2", fx.dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("detect: 10 conditions after every epoch"), std::string::npos) << r.err;
  const std::string csv = slurp(two / "metrics.csv");
  const auto m = markers(csv);
  ASSERT_EQ(m.size(), 10u) << csv;
  EXPECT_EQ(m.at("soft_poisson").size(), 2u);
  EXPECT_EQ(m.at("soft_weighted").size(), 2u);
  ASSERT_EQ(run_cli(job + one.string() + " --threads 1 --quiet", fx.dir.path).code, 0);
  EXPECT_EQ(slurp(one / "metrics.csv"), csv);

  const Result bad = run_cli("train " + fx.job.string() + " --set detect.soft=maybe --out " +
                                 (fx.dir.path / "soft-bad").string(),
                             fx.dir.path);
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--set detect.soft=maybe"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("key 'detect.soft': expected true or false"), std::string::npos)
      << bad.err;
}

// Each attenuated condition's own mask and error rows beside its markers, and `evaluate`
// giving a saved run's val_loss on its test set as the trainer wrote it.
TEST(TrainDetect, ConditionMasksRowsAndEvaluateReproducesTheTrainersLoss) {
  const Fixture& fx = fixture();
  const fs::path out = fx.dir.path / "masks";
  ASSERT_EQ(run_cli("train " + fx.job.string() + " --out " + out.string() + " --reps 1 --quiet",
                    fx.dir.path)
                .code,
            0);
  const std::string csv = slurp(out / "metrics.csv");
  for (const char* cond : {"MIW", "WS0", "WS5"})
    for (const char* metric : {"main_masked", "flow_iou", "val_main"})
      EXPECT_NE(csv.find("1,0,0,1," + std::string(cond) + "," + metric + ","), std::string::npos)
          << cond << " " << metric << "\n"
          << csv;
  EXPECT_EQ(csv.find(",raw,main_masked,"), std::string::npos);  // raw has no mask
  // The last epoch's val_loss, as written (9 significant digits).
  const std::string key = "1,0,0,1,-,val_loss,";
  const std::size_t at = csv.find(key);
  ASSERT_NE(at, std::string::npos) << csv;
  const double want = std::stod(csv.substr(at + key.size()));
  fs::path ckpt;
  for (const auto& e : fs::recursive_directory_iterator(out))
    if (e.path().filename() == "checkpoint.bin") ckpt = e.path();
  ASSERT_FALSE(ckpt.empty());
  const auto ev = efference::testing::run_cli_output(
      "evaluate " + fx.data.string() + " " + ckpt.string() + " --format json", fx.dir.path);
  ASSERT_EQ(ev.code, 0) << ev.err;
  const std::size_t v = ev.out.find("\"val_loss\": ");
  ASSERT_NE(v, std::string::npos) << ev.out;
  EXPECT_NEAR(std::stod(ev.out.substr(v + 12)), want, 1e-8 * want) << ev.out;
  const Result bad = run_cli(
      "evaluate " + fx.data.string() + " " + ckpt.string() + " --scaling minmax", fx.dir.path);
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--scaling"), std::string::npos) << bad.err;
}
