// Slow: learning on a small DS1 made by the real generator, with the paper's settings.
// Asserts that the validation loss falls and ends below that of predicting the training
// mean flow on every pixel.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "fake_model.hpp"
#include "train/trainer.hpp"

namespace efference::train {
namespace {

namespace fs = std::filesystem;

TEST(Ds1, ValidationLossFallsBelowTheMeanFlowPredictor) {
  const fs::path dir =
      fs::temp_directory_path() / ("efference_train_ds1_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path ds = dir / "ds1.h5";
  const std::string cmd = std::string(EFFERENCE_BINARY) + " generate " + EFFERENCE_SOURCE_DIR +
                          "/datasets/ds1.toml --samples 600 --quiet --out " + ds.string();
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
  std::printf("DS1 600 samples: mean-flow loss %.6g\nval_loss:", baseline);
  for (double v : val) std::printf(" %.6g", v);
  std::printf("\nval_main:");
  for (double v : main) std::printf(" %.6g", v);
  std::printf("\n");
  EXPECT_LT(val.back(), val.front());
  EXPECT_LT(main.back(), baseline);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace efference::train
