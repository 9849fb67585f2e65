// Slow: learning on DS1 made by the real generator, at the paper's size (25,000 samples)
// and settings (batch 32, Adam 1e-3, 10 epochs). The criterion: the validation loss
// falls over the epochs and the main output's loss ends well below (< 0.8x) that of
// predicting the training mean flow on every pixel, measured on the same test set.
//
// The criterion is asserted for the authors' training step (variant "as-coded"), the one
// that produced the paper's results, as the mean over two independently seeded runs (the
// paper reports means over runs; single runs differ in how long the output ReLU stays dead
// at the start). The paper variant's numbers are printed beside it: its one dropout pass
// learns more slowly (see src/nn/VARIANTS.md, "Learning on DS1").
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "fake_model.hpp"
#include "train/trainer.hpp"

namespace efference::train {
namespace {

namespace fs = std::filesystem;

constexpr int kSamples = 25000;

struct Curve {
  std::vector<double> val, main, active;
};

Curve train_once(const TrainData& data, const nn::ModelOptions& model, std::uint64_t seed) {
  RunSpec spec;
  spec.seed = seed;
  spec.model = model;
  spec.quiet = true;
  const RunResult r = train_run(spec, data);
  Curve c;
  for (const auto& row : r.loop.metrics) {
    if (row.metric == "val_loss") c.val.push_back(row.value);
    if (row.metric == "val_main") c.main.push_back(row.value);
    if (row.metric == "main_active") c.active.push_back(row.value);
  }
  return c;
}

void print(const char* what, const std::vector<double>& v) {
  std::printf("  %s:", what);
  for (double x : v) std::printf(" %.4g", x);
  std::printf("\n");
}

TEST(Ds1, ValidationLossFallsBelowTheMeanFlowPredictor) {
  const fs::path dir =
      fs::temp_directory_path() / ("efference_train_ds1_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path ds = dir / "ds1.h5";
  const std::string cmd = std::string(EFFERENCE_BINARY) + " generate " + EFFERENCE_SOURCE_DIR +
                          "/datasets/ds1.toml --samples " + std::to_string(kSamples) +
                          " --quiet --out " + ds.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const TrainData data = TrainData::load({{ds}}, ds, Scaling::Limits);
  const double baseline = testing::mean_flow_loss(*data.view().phases[0], data.test());
  std::printf("DS1 %d samples: mean-flow loss %.4g on the test set\n", kSamples, baseline);

  const Curve paper = train_once(data, nn::ModelOptions::paper(), 1);
  std::printf("variant paper, seed 1 (reported, not asserted):\n");
  print("val_loss", paper.val);
  print("val_main", paper.main);
  print("main_active", paper.active);
  std::printf("  final val_main / mean-flow loss: %.3f\n", paper.main.back() / baseline);

  double mean_final = 0;
  for (std::uint64_t seed : {1, 2}) {
    const Curve c = train_once(data, nn::ModelOptions::as_coded(), seed);
    std::printf("variant as-coded, seed %llu:\n", static_cast<unsigned long long>(seed));
    print("val_loss", c.val);
    print("val_main", c.main);
    print("main_active", c.active);
    std::printf("  final val_main / mean-flow loss: %.3f\n", c.main.back() / baseline);
    ASSERT_EQ(c.val.size(), 10u);
    // Falls over the epochs, not only at one of them: the last three below the first.
    for (std::size_t e = c.val.size() - 3; e < c.val.size(); ++e)
      EXPECT_LT(c.val[e], c.val.front()) << "seed " << seed << " epoch " << e;
    mean_final += c.main.back() / 2;
  }
  std::printf("as-coded mean final val_main / mean-flow loss: %.3f\n", mean_final / baseline);
  EXPECT_LT(mean_final, 0.8 * baseline);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace efference::train
