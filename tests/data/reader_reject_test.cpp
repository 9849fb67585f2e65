// The reader must refuse damaged or foreign files with an InputError naming the file and
// the dataset or attribute; each case edits a valid file with the HDF5 C API.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "test_util.hpp"

namespace efference::data {
namespace {

using testing::make_background;
using testing::make_info;
using testing::make_samples;
using testing::TempDir;

constexpr int kW = 12, kH = 9;

std::filesystem::path write_valid(const std::filesystem::path& dir, Samples s) {
  const auto p = dir / "v.h5";
  DatasetWriter w(p, make_info(kW, kH), make_background(kW, kH));
  w.append(s);
  w.close();
  return p;
}

void edit(const std::filesystem::path& p, const std::function<void(hid_t)>& fn) {
  const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  fn(f);
  H5Fclose(f);
}

void replace_dataset(hid_t f, const char* path, hid_t type, std::vector<hsize_t> dims) {
  ASSERT_GE(H5Ldelete(f, path, H5P_DEFAULT), 0);
  const hid_t s = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t d = H5Dcreate2(f, path, type, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  H5Dclose(d);
  H5Sclose(s);
}

void set_int_attr(hid_t f, const char* name, hid_t type, std::int64_t v) {
  H5Adelete(f, name);
  const hid_t s = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(f, name, type, s, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT64, &v);
  H5Aclose(a);
  H5Sclose(s);
}

// Expects read_samples (and so read_info for header faults) to throw InputError whose
// message names the file and `what`.
void expect_rejected(const std::filesystem::path& p, const std::string& what) {
  try {
    read_samples(p, 0, -1, true);
    FAIL() << "accepted a file with a bad " << what;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(p.string()), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
}

TEST(DatasetReader, RejectsNaNAndInfInEveryFloatField) {
  struct Case {
    const char* name;
    std::function<void(Samples&)> poison;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<Case> cases = {
      {"/samples/flow", [&](Samples& s) { s.flow[1500] = nan; }},
      {"/samples/joints", [&](Samples& s) { s.joints[3] = inf; }},
      {"/samples/commands", [&](Samples& s) { s.commands[20] = -inf; }},
      {"/samples/marker_visible", [&](Samples& s) { s.marker_visible[0] = nan; }},
      {"/samples/time", [&](Samples& s) { s.time[2] = std::nan(""); }},
  };
  for (const Case& c : cases) {
    TempDir dir("rej-nan");
    Samples s = make_samples(0, 4, kW, kH);
    c.poison(s);
    expect_rejected(write_valid(dir.path, s), c.name);
  }
}

TEST(DatasetReader, RejectsSchemaAndShapeFaults) {
  struct Case {
    const char* what;
    std::function<void(hid_t)> damage;
  };
  const std::vector<Case> cases = {
      // A version this build does not know, though nothing else is amiss.
      {"schema_version",
       [](hid_t f) { set_int_attr(f, "schema_version", H5T_STD_I32LE, kSchemaVersion + 1); }},
      // Rows that cannot lie in the collection the file says it is part of.
      {"first_sample", [](hid_t f) { set_int_attr(f, "first_sample", H5T_STD_I64LE, 1000000); }},
      {"samples", [](hid_t f) { set_int_attr(f, "samples", H5T_STD_I64LE, 3); }},
      {"/samples/joints", [](hid_t f) { H5Ldelete(f, "/samples/joints", H5P_DEFAULT); }},
      {"/samples/marker_visible",
       [](hid_t f) {
         replace_dataset(f, "/samples/marker_visible", H5T_IEEE_F32LE, {4, 8});
       }},
      {"/samples/flow",
       [](hid_t f) {
         replace_dataset(f, "/samples/flow", H5T_IEEE_F64LE, {4, 32, 32});
       }},
      {"/samples/image_hi",
       [](hid_t f) {
         replace_dataset(f, "/samples/image_hi", H5T_STD_U8LE, {4, kH, kW + 1});
       }},
      {"/samples/source",
       [](hid_t f) {
         replace_dataset(f, "/samples/source", H5T_STD_I8LE, {4, 32, 32});
       }},
      {"scenario", [](hid_t f) { H5Adelete(f, "scenario"); }},
      {"/background/image_hi", [](hid_t f) { H5Ldelete(f, "/background/image_hi", H5P_DEFAULT); }},
  };
  for (const Case& c : cases) {
    TempDir dir("rej-schema");
    const auto p = write_valid(dir.path, make_samples(0, 4, kW, kH));
    edit(p, c.damage);
    expect_rejected(p, c.what);
  }
}

// Schema version 2's true motion: the pair must come whole, shaped (N,32,32,2) and (N,32,32),
// finite, valid 0 or 1, and zero where invalid.
TEST(DatasetReader, RejectsDamagedTrueMotion) {
  struct Case {
    const char* what;
    std::function<void(Samples&)> poison;
    std::function<void(hid_t)> damage;
  };
  const std::vector<Case> cases = {
      {"/samples/flow_true", [](Samples& s) { s.flow_true[9] = std::nanf(""); }, nullptr},
      {"/samples/flow_true_valid", [](Samples& s) { s.flow_true_valid[40] = 2; }, nullptr},
      {"/samples/flow_true", [](Samples& s) { s.flow_true[0] = 0.5f; }, nullptr},  // cell 0 invalid
      {"/samples/flow_true_valid", nullptr,
       [](hid_t f) { H5Ldelete(f, "/samples/flow_true_valid", H5P_DEFAULT); }},
      {"/samples/flow_true_valid", nullptr,
       [](hid_t f) { H5Ldelete(f, "/samples/flow_true", H5P_DEFAULT); }},
      {"/samples/flow_true", nullptr,
       [](hid_t f) {
         replace_dataset(f, "/samples/flow_true", H5T_IEEE_F32LE, {4, 32, 32});
       }},
  };
  for (const Case& c : cases) {
    TempDir dir("rej-ft");
    Samples s = make_samples(0, 4, kW, kH);
    testing::add_flow_true(s, 0);
    if (c.poison) c.poison(s);
    const auto p = dir.path / "t.h5";
    DatasetInfo info = make_info(kW, kH);
    info.flow_true = true;
    {
      DatasetWriter w(p, info, make_background(kW, kH));
      w.append(s);
      w.close();
    }
    if (c.damage) edit(p, c.damage);
    expect_rejected(p, c.what);
  }
}

// Schema version 4's direction: an angle outside [-pi, pi] (or NaN) is refused, and so is
// the dataset in a file that says it is of version 3 (which had none). A version 3 file
// without it is read.
TEST(DatasetReader, DirectionInRangeAndOnlyFromVersion4) {
  TempDir dir("rej-dir");
  Samples s = make_samples(0, 4, kW, kH);
  s.flow_direction.assign(static_cast<std::size_t>(s.count) * kImage * kImage, 0.5f);
  DatasetInfo info = make_info(kW, kH);
  info.flow_direction = true;
  auto write = [&](const std::string& name, const Samples& samples) {
    const auto p = dir.path / name;
    DatasetWriter w(p, info, make_background(kW, kH));
    w.append(samples);
    w.close();
    return p;
  };
  const auto good = write("good.h5", s);
  EXPECT_EQ(read_samples(good).flow_direction, s.flow_direction);
  Samples bad = s;
  bad.flow_direction[100] = 3.2f;
  expect_rejected(write("range.h5", bad), "/samples/flow_direction");
  bad.flow_direction[100] = std::nanf("");
  expect_rejected(write("nan.h5", bad), "/samples/flow_direction");
  edit(good, [](hid_t f) { set_int_attr(f, "schema_version", H5T_STD_I32LE, 3); });
  expect_rejected(good, "/samples/flow_direction");
  const auto v3 = write_valid(dir.path, make_samples(0, 4, kW, kH));
  edit(v3, [](hid_t f) { set_int_attr(f, "schema_version", H5T_STD_I32LE, 3); });
  EXPECT_EQ(read_info(v3).schema_version, 3);
  EXPECT_FALSE(read_info(v3).flow_direction);
}

TEST(DatasetReader, RejectsSourceOutOfRange) {
  TempDir dir("rej-src");
  Samples s = make_samples(0, 4, kW, kH);
  s.source[77] = 3;
  expect_rejected(write_valid(dir.path, s), "/samples/source");
}

TEST(DatasetReader, RejectsMissingAndForeignFiles) {
  TempDir dir("rej-file");
  expect_rejected(dir.path / "nope.h5", "no such file");
  const auto txt = dir.path / "text.h5";
  std::ofstream(txt) << "not hdf5\n";
  expect_rejected(txt, "not an HDF5 file");
}

// With no file descriptor left a valid file is not "not an HDF5 file": the message says
// what ran out.
TEST(DatasetReader, NoDescriptorLeftIsAResourceErrorNotAForeignFile) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the sanitizers' runtime needs descriptors of its own (the Release run "
                  "checks this)";
#endif
  TempDir dir("rej-emfile");
  const auto good = write_valid(dir.path, make_samples(0, 4, kW, kH));
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &old), 0);
  rlimit low = old;
  low.rlim_cur = 64;
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &low), 0);
  std::vector<int> fds;
  for (int fd; (fd = ::open("/dev/null", O_RDONLY)) >= 0;) fds.push_back(fd);
  std::string what;
  try {
    read_info(good);
  } catch (const ResourceError& e) {
    what = e.what();
  } catch (const std::exception& e) {
    what = std::string("another error: ") + e.what();
  }
  for (int fd : fds) ::close(fd);
  ::setrlimit(RLIMIT_NOFILE, &old);
  EXPECT_NE(what.find("too many open files"), std::string::npos) << what;
  EXPECT_EQ(what.find("not an HDF5 file"), std::string::npos) << what;
  EXPECT_NO_THROW(read_info(good));
}

// Every dataset carries a checksum; a file whose stored bytes changed is refused, naming the
// dataset, and one whose dataset lost its checksum too.
TEST(DatasetReader, ChangedBytesAreRefusedNamingTheDataset) {
  TempDir dir("rej-checksum");
  const auto good = write_valid(dir.path, make_samples(0, 4, kW, kH));
  EXPECT_NO_THROW(verify_checksums(good));
  const hid_t f = H5Fopen(good.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, "/background/image_hi", H5P_DEFAULT);
  const hid_t space = H5Dget_space(d);
  hsize_t offset[2] = {0, 0};
  unsigned mask = 0;
  haddr_t addr = 0;
  hsize_t size = 0;
  ASSERT_GE(H5Dget_chunk_info(d, space, 0, offset, &mask, &addr, &size), 0);
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  {
    std::fstream io(good, std::ios::in | std::ios::out | std::ios::binary);
    io.seekg(static_cast<std::streamoff>(addr + 1));
    char c = 0;
    io.get(c);
    io.seekp(static_cast<std::streamoff>(addr + 1));
    io.put(static_cast<char>(c ^ 0x21));
  }
  EXPECT_NO_THROW(read_info(good));  // the attributes and shapes are intact
  try {
    verify_checksums(good);
    ADD_FAILURE() << "a changed byte passed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/background/image_hi: read failed: its checksum"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(read_background(good), InputError);
}

}  // namespace
}  // namespace efference::data
