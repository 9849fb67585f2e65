#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "test_util.hpp"

namespace efference::data {
namespace {

using testing::count_entries;
using testing::make_background;
using testing::make_info;
using testing::make_samples;
using testing::slurp;
using testing::TempDir;

constexpr int kW = 20, kH = 15;

void write_blocks(const std::filesystem::path& p, std::int64_t n,
                  const std::vector<std::int64_t>& blocks, WriterOptions opt = {}) {
  DatasetWriter w(p, make_info(kW, kH), make_background(kW, kH), opt);
  std::int64_t first = 0;
  for (std::int64_t b : blocks) {
    w.append(make_samples(first, b, kW, kH));
    first += b;
  }
  ASSERT_EQ(first, n);
  w.close();
}

TEST(Dataset, RoundTripAllFieldsAndAttributes) {
  TempDir dir("data-rt");
  const auto p = dir.path / "a.h5";
  write_blocks(p, 37, {5, 13, 19}, {4, 8});
  const DatasetInfo info = read_info(p);
  const DatasetInfo want = make_info(kW, kH);
  EXPECT_EQ(info.schema_version, kSchemaVersion);
  EXPECT_EQ(info.scenario, want.scenario);
  EXPECT_EQ(info.seed, want.seed);
  EXPECT_EQ(info.config, want.config);
  EXPECT_EQ(info.config_hash, want.config_hash);
  EXPECT_EQ(info.efference_version, want.efference_version);
  EXPECT_EQ(info.library_versions, want.library_versions);
  EXPECT_EQ(info.samples, 37);
  EXPECT_EQ(info.hi_width, kW);
  EXPECT_EQ(info.hi_height, kH);
  EXPECT_EQ(info.episode_samples, 10);
  EXPECT_EQ(info.sample_period_s, 0.2);
  EXPECT_EQ(info.flow_scale, 52.0f);
  EXPECT_FALSE(info.flow_true);

  const Samples all = make_samples(0, 37, kW, kH);
  const Samples got = read_samples(p, 0, -1, true);
  ASSERT_EQ(got.count, 37);
  EXPECT_EQ(got.image, all.image);
  EXPECT_EQ(got.image_hi, all.image_hi);
  EXPECT_EQ(got.joints, all.joints);
  EXPECT_EQ(got.commands, all.commands);
  EXPECT_EQ(got.flow, all.flow);
  EXPECT_EQ(got.time, all.time);
  EXPECT_EQ(got.marker_visible, all.marker_visible);
  EXPECT_EQ(got.source, all.source);
  EXPECT_EQ(got.episode, all.episode);
  EXPECT_TRUE(got.flow_true.empty());
  EXPECT_TRUE(got.flow_true_valid.empty());

  // A range, without the detection images.
  const Samples part = read_samples(p, 11, 9, false);
  const Samples want_part = make_samples(11, 9, kW, kH);
  EXPECT_EQ(part.count, 9);
  EXPECT_TRUE(part.image_hi.empty());
  EXPECT_EQ(part.flow, want_part.flow);
  EXPECT_EQ(part.joints, want_part.joints);
  EXPECT_THROW(read_samples(p, 30, 8), InputError);
  EXPECT_THROW(read_samples(p, -1, 2), InputError);

  const Background bg = read_background(p);
  const Background want_bg = make_background(kW, kH);
  EXPECT_EQ(bg.image, want_bg.image);
  EXPECT_EQ(bg.image_hi, want_bg.image_hi);
  EXPECT_EQ(bg.hi_width, kW);
}

// Schema version 2: /samples/flow_true and flow_true_valid when the file is opened with
// them, in any block split and any range.
TEST(Dataset, RoundTripTrueMotion) {
  TempDir dir("data-ft");
  const auto p = dir.path / "t.h5";
  DatasetInfo info = make_info(kW, kH);
  info.flow_true = true;
  {
    DatasetWriter w(p, info, make_background(kW, kH));
    for (const auto& [first, n] : {std::pair{0, 6}, std::pair{6, 11}}) {
      Samples s = make_samples(first, n, kW, kH);
      testing::add_flow_true(s, first);
      w.append(s);
    }
    // A block without the fields does not fit this file.
    EXPECT_THROW(w.append(make_samples(17, 2, kW, kH)), InputError);
    w.close();
  }
  EXPECT_TRUE(read_info(p).flow_true);
  Samples want = make_samples(0, 17, kW, kH);
  testing::add_flow_true(want, 0);
  const Samples got = read_samples(p);
  EXPECT_EQ(got.flow_true, want.flow_true);
  EXPECT_EQ(got.flow_true_valid, want.flow_true_valid);
  EXPECT_EQ(got.flow, want.flow);
  Samples want_part = make_samples(5, 4, kW, kH);
  testing::add_flow_true(want_part, 5);
  const Samples part = read_samples(p, 5, 4);
  EXPECT_EQ(part.flow_true, want_part.flow_true);
  EXPECT_EQ(part.flow_true_valid, want_part.flow_true_valid);

  // A file opened without them refuses a block that carries them.
  DatasetWriter plain(dir.path / "plain.h5", make_info(kW, kH), make_background(kW, kH));
  Samples with = make_samples(0, 3, kW, kH);
  testing::add_flow_true(with, 0);
  try {
    plain.append(with);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/samples/flow_true"), std::string::npos) << e.what();
  }
}

TEST(Dataset, BytesDoNotDependOnBlockSplit) {
  TempDir dir("data-split");
  write_blocks(dir.path / "one.h5", 37, {37});
  write_blocks(dir.path / "many.h5", 37, {1, 2, 3, 10, 21});
  write_blocks(dir.path / "again.h5", 37, {1, 2, 3, 10, 21});
  const std::string a = slurp(dir.path / "one.h5"), b = slurp(dir.path / "many.h5"),
                    c = slurp(dir.path / "again.h5");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "block split changed the file bytes";
  EXPECT_TRUE(b == c) << "two identical writes differ (timestamps?)";
}

TEST(Dataset, EmptyDatasetIsValid) {
  TempDir dir("data-empty");
  write_blocks(dir.path / "e.h5", 0, {});
  EXPECT_EQ(read_info(dir.path / "e.h5").samples, 0);
  EXPECT_EQ(read_samples(dir.path / "e.h5").count, 0);
}

TEST(Dataset, WithoutCloseNothingIsLeft) {
  TempDir dir("data-kill");
  {
    DatasetWriter w(dir.path / "x.h5", make_info(kW, kH), make_background(kW, kH));
    w.append(make_samples(0, 30, kW, kH));
    // The temporary exists while writing, under another name.
    EXPECT_FALSE(std::filesystem::exists(dir.path / "x.h5"));
    EXPECT_EQ(count_entries(dir.path), 1);
  }
  EXPECT_EQ(count_entries(dir.path), 0);
}

TEST(Dataset, UnwritableDirectoryIsIoErrorBeforeAnything) {
  TempDir dir("data-ro");
  // Paths no one can write, even root: a missing directory, a regular file as directory.
  EXPECT_THROW(
      DatasetWriter(dir.path / "missing" / "x.h5", make_info(kW, kH), make_background(kW, kH)),
      IoError);
  std::ofstream(dir.path / "plain") << "x";
  EXPECT_THROW(
      DatasetWriter(dir.path / "plain" / "x.h5", make_info(kW, kH), make_background(kW, kH)),
      IoError);
  EXPECT_EQ(count_entries(dir.path), 1);
  const auto ro = dir.path / "ro";
  std::filesystem::create_directories(ro);
  ::chmod(ro.c_str(), 0555);
  if (::access(ro.c_str(), W_OK) == 0) {
    ::chmod(ro.c_str(), 0755);
    GTEST_SKIP() << "running as root: a read-only mode does not bind";
  }
  try {
    DatasetWriter w(ro / "x.h5", make_info(kW, kH), make_background(kW, kH));
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find((ro / "x.h5").string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(count_entries(ro), 0);
  ::chmod(ro.c_str(), 0755);
}

TEST(Dataset, BlockWithWrongSizesIsRejected) {
  TempDir dir("data-bad");
  DatasetWriter w(dir.path / "x.h5", make_info(kW, kH), make_background(kW, kH));
  Samples s = make_samples(0, 3, kW, kH);
  s.flow.pop_back();
  try {
    w.append(s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/samples/flow"), std::string::npos) << e.what();
  }
}

// h5py and h5dump read the file on their own: the schema is not only our reader's opinion.
TEST(Dataset, ReadableByH5pyAndH5dump) {
  TempDir dir("data-h5py");
  const auto p = dir.path / "a.h5";
  write_blocks(p, 37, {20, 17});
  const std::string script = std::string(EFFERENCE_SOURCE_DIR) + "/tests/data/check_schema.py";
  const std::string cmd =
      "/usr/bin/python3 " + script + " " + p.string() + " --samples 37 --hi 20x15";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto dump = dir.path / "dump.txt";
  const std::string hcmd = "h5dump -H " + p.string() + " > " + dump.string();
  ASSERT_EQ(std::system(hcmd.c_str()), 0) << hcmd;
  const std::string text = slurp(dump);
  for (const char* s : {"DATASET \"image_hi\"", "DATASET \"flow\"", "( 37, 32, 32 )",
                        "( 37, 15, 20 )", "H5T_IEEE_F32LE", "ATTRIBUTE \"schema_version\"",
                        "ATTRIBUTE \"config\"", "GROUP \"background\""})
    EXPECT_NE(text.find(s), std::string::npos) << "h5dump -H lacks " << s;

  // With the true motion.
  DatasetInfo info = make_info(kW, kH);
  info.flow_true = true;
  const auto t = dir.path / "t.h5";
  {
    DatasetWriter w(t, info, make_background(kW, kH));
    Samples s = make_samples(0, 9, kW, kH);
    testing::add_flow_true(s, 0);
    w.append(s);
    w.close();
  }
  const std::string tcmd =
      "/usr/bin/python3 " + script + " " + t.string() + " --samples 9 --hi 20x15 --flow-true";
  EXPECT_EQ(std::system(tcmd.c_str()), 0) << tcmd;
  // And the checker itself tells the two apart.
  const std::string wrong = "/usr/bin/python3 " + script + " " + p.string() +
                            " --samples 37 --hi 20x15 --flow-true 2> /dev/null";
  EXPECT_NE(std::system(wrong.c_str()), 0) << wrong;
}

}  // namespace
}  // namespace efference::data
