// Slow: learning on DS1 made by the real generator, at the paper's size (25,000 samples)
// and settings (batch 32, Adam 1e-3, 10 epochs). The criterion: the validation loss
// falls over the epochs and the main output's loss ends well below (< 0.8x) that of
// predicting the training mean flow on every pixel, measured on the same test set.
//
// The criterion is asserted for every one of four independently seeded runs of the jobs'
// default model: the authors' training step (variant "as-coded") with a leaky output in
// training, clipped at 0 for prediction, and the last kernel initialised at a tenth of
// Keras' scale (docs/model.md, "The dying output and its remedy"). Each run must also stay
// alive and must not mask the whole image: its share of test pixels predicted above the attenuation
// threshold stays below half. The strict variants' numbers are printed beside it, not asserted:
// their output ReLU dies in most runs.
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
  std::vector<double> val, main, active, masked;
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
    if (row.metric == "main_masked") c.masked.push_back(row.value);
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

  for (const auto& [name, o] : {std::pair{"paper", nn::ModelOptions::paper()},
                                std::pair{"as-coded", nn::ModelOptions::as_coded()}}) {
    const Curve c = train_once(data, o, 1);
    std::printf("strict variant %s, seed 1 (reported, not asserted):\n", name);
    print("val_main", c.main);
    print("main_active", c.active);
    std::printf("  final val_main / mean-flow loss: %.3f\n", c.main.back() / baseline);
  }

  nn::ModelOptions remedy = nn::ModelOptions::as_coded();
  remedy.output = nn::OutputActivation::Leaky;
  remedy.output_slope = 0.01;
  remedy.output_init = 0.1;
  for (std::uint64_t seed : {1, 2, 3, 4}) {
    const Curve c = train_once(data, remedy, seed);
    std::printf("default (as-coded, leaky output, output_init 0.1), seed %llu:\n",
                static_cast<unsigned long long>(seed));
    print("val_loss", c.val);
    print("val_main", c.main);
    print("main_active", c.active);
    print("main_masked", c.masked);
    std::printf("  final val_main / mean-flow loss: %.3f\n", c.main.back() / baseline);
    ASSERT_EQ(c.val.size(), 10u);
    // Falls over the epochs, not only at one of them: the last three below the first.
    for (std::size_t e = c.val.size() - 3; e < c.val.size(); ++e)
      EXPECT_LT(c.val[e], c.val.front()) << "seed " << seed << " epoch " << e;
    EXPECT_LT(c.main.back(), 0.8 * baseline) << "seed " << seed;
    EXPECT_GT(c.active.back(), 0.0) << "seed " << seed;
    EXPECT_LT(c.masked.back(), 0.5) << "seed " << seed;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace efference::train
