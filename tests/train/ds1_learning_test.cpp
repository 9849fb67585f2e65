// Slow: learning on a small DS1 made by the real generator, with the paper's settings
// (batch 32, Adam 1e-3, 10 epochs). The criterion: the validation loss falls over
// epochs and the main output's loss ends well below (< 0.8x) that of predicting the
// training mean flow on every pixel, measured on the same test set.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "fake_model.hpp"
#include "train/trainer.hpp"

namespace efference::train {
namespace {

namespace fs = std::filesystem;

constexpr int kSamples = 4000;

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
  RunSpec spec;
  spec.seed = 1;
  spec.model = nn::ModelOptions::paper();
  spec.quiet = true;
  const RunResult r = train_run(spec, data);
  const double baseline = testing::mean_flow_loss(*data.view().phases[0], data.test());
  std::vector<double> val, main;
  for (const auto& row : r.loop.metrics) {
    if (row.metric == "val_loss") val.push_back(row.value);
    if (row.metric == "val_main") main.push_back(row.value);
  }
  ASSERT_EQ(val.size(), 10u);
  std::printf("DS1 %d samples: mean-flow loss %.6g\nval_loss:", kSamples, baseline);
  for (double v : val) std::printf(" %.6g", v);
  std::printf("\nval_main:");
  for (double v : main) std::printf(" %.6g", v);
  std::printf("\n");
  // Falls over the epochs, not only at one of them: the last three below the first.
  for (std::size_t e = val.size() - 3; e < val.size(); ++e) EXPECT_LT(val[e], val.front()) << e;
  EXPECT_LT(main.back(), 0.8 * baseline);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace efference::train
