#include "train/checkpoint.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace efference::train {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("efference_train_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Checkpoint sample() {
  Checkpoint c;
  c.config_hash = "0123456789abcdef";
  c.run_seed = 42;
  c.layout_hash = 7;
  c.experiment = 4;
  c.run = 3;
  c.phase = 2;
  c.epoch = 9;
  c.adam_step = 7430;
  c.lr = 1e-3, c.beta1 = 0.9, c.beta2 = 0.999, c.eps = 1e-7;
  c.params = {1.5f, -2.25f, 3.0f};
  c.m = {0.1f, 0.2f, 0.3f};
  c.v = {0.01f, 0.02f, 0.03f};
  c.metrics = {{"4", 2, 3, 9, "-", "val_loss", 0.0123456789012345},
               {"4", 2, 3, 9, "MIW", "markers", 3.5}};
  return c;
}

std::string error_of(const fs::path& p) {
  try {
    read_checkpoint(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Checkpoint, RoundTripIsExact) {
  const auto d = temp_dir("ckpt_rt");
  const Checkpoint c = sample();
  write_checkpoint(d / "c.bin", c);
  const Checkpoint r = read_checkpoint(d / "c.bin");
  EXPECT_EQ(r.config_hash, c.config_hash);
  EXPECT_EQ(r.run_seed, c.run_seed);
  EXPECT_EQ(r.layout_hash, c.layout_hash);
  EXPECT_EQ(r.experiment, 4);
  EXPECT_EQ(r.run, 3);
  EXPECT_EQ(r.phase, 2);
  EXPECT_EQ(r.epoch, 9);
  EXPECT_EQ(r.adam_step, 7430u);
  EXPECT_EQ(r.eps, 1e-7);
  EXPECT_EQ(r.params, c.params);
  EXPECT_EQ(r.m, c.m);
  EXPECT_EQ(r.v, c.v);
  ASSERT_EQ(r.metrics.size(), 2u);
  EXPECT_EQ(r.metrics[0].value, 0.0123456789012345);
  EXPECT_EQ(r.metrics[1].condition, "MIW");
  EXPECT_EQ(r.metrics[1].metric, "markers");
  // Writing what was read gives the same bytes.
  write_checkpoint(d / "d.bin", r);
  EXPECT_EQ(read_file(d / "c.bin"), read_file(d / "d.bin"));
  fs::remove_all(d);
}

TEST(Checkpoint, TruncatedCorruptAndForeignFilesAreRefused) {
  const auto d = temp_dir("ckpt_bad");
  write_checkpoint(d / "c.bin", sample());
  const std::string bytes = read_file(d / "c.bin");

  write_file_atomic(d / "trunc.bin", bytes.substr(0, bytes.size() - 5));
  EXPECT_NE(error_of(d / "trunc.bin").find("truncated"), std::string::npos)
      << error_of(d / "trunc.bin");
  EXPECT_NE(error_of(d / "trunc.bin").find("trunc.bin"), std::string::npos);

  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  write_file_atomic(d / "flip.bin", flipped);
  EXPECT_NE(error_of(d / "flip.bin").find("checksum"), std::string::npos)
      << error_of(d / "flip.bin");

  write_file_atomic(d / "text.bin", "experiment,phase\n1,2\n");
  EXPECT_NE(error_of(d / "text.bin").find("bad magic"), std::string::npos);

  std::string future = bytes;
  future[8] = 9;  // version
  write_file_atomic(d / "future.bin", future);
  EXPECT_NE(error_of(d / "future.bin").find("version 9"), std::string::npos);

  write_file_atomic(d / "empty.bin", "");
  EXPECT_NE(error_of(d / "empty.bin").find("bad magic"), std::string::npos);
  fs::remove_all(d);
}

}  // namespace
}  // namespace efference::train
