// Reader: every shape, type and attribute is checked against the schema table before any
// data is handed out, and float fields are scanned for NaN/Inf, so the trainer can trust
// what it gets.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/hdf5_util.hpp"
#include "data/schema.hpp"

namespace efference::data {
namespace {

using h5::Kind;

[[noreturn]] void bad(const std::string& file, const std::string& obj, const std::string& what) {
  throw InputError(file + ": " + obj + ": " + what);
}

h5::Handle open_file(const std::filesystem::path& path) {
  h5::silence_errors();
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    bad(name, "file", "is a directory, expected an HDF5 file");
  if (!std::filesystem::is_regular_file(path, ec)) bad(name, "file", "no such file");
  // Opened first by ourselves: a file that cannot be opened (no descriptor left, no
  // permission) is not a file that is not HDF5.
  const int fd = ::open(name.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw_system_error("cannot open " + name, errno);
  ::close(fd);
  const htri_t is_hdf5 = H5Fis_hdf5(name.c_str());
  if (is_hdf5 < 0) {
    // HDF5 could not open it although we could a moment ago: try once more for the reason.
    const int again = ::open(name.c_str(), O_RDONLY | O_CLOEXEC);
    if (again < 0) throw_system_error("cannot open " + name, errno);
    ::close(again);
  }
  if (is_hdf5 <= 0) bad(name, "file", "not an HDF5 file");
  return h5::file(h5::check(H5Fopen(name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), Kind::Input, name,
                            "file", "cannot open (corrupt or truncated?)"));
}

h5::Handle open_attr(hid_t f, const std::string& file, const char* attr) {
  if (H5Aexists(f, attr) <= 0) bad(file, std::string("attribute ") + attr, "missing");
  return h5::attribute(h5::check(H5Aopen(f, attr, H5P_DEFAULT), Kind::Input, file,
                                 std::string("attribute ") + attr, "cannot open"));
}

void expect_scalar(hid_t a, const std::string& file, const char* attr) {
  h5::Handle s = h5::dataspace(H5Aget_space(a));
  if (H5Sget_simple_extent_type(s.get()) != H5S_SCALAR)
    bad(file, std::string("attribute ") + attr, "expected a scalar");
}

std::string read_string_attr(hid_t f, const std::string& file, const char* attr) {
  h5::Handle a = open_attr(f, file, attr);
  expect_scalar(a.get(), file, attr);
  h5::Handle ft = h5::datatype(H5Aget_type(a.get()));
  if (H5Tget_class(ft.get()) != H5T_STRING)
    bad(file, std::string("attribute ") + attr, "expected a string");
  if (H5Tis_variable_str(ft.get()) > 0) {
    h5::Handle mt = h5::vlen_string_type();
    char* p = nullptr;
    h5::check_rc(H5Aread(a.get(), mt.get(), &p), Kind::Input, file,
                 std::string("attribute ") + attr, "cannot read");
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const std::size_t n = H5Tget_size(ft.get());
  std::string s(n, '\0');
  h5::check_rc(H5Aread(a.get(), ft.get(), s.data()), Kind::Input, file,
               std::string("attribute ") + attr, "cannot read");
  s.resize(std::strlen(s.c_str()));
  return s;
}

template <class T>
T read_num_attr(hid_t f, const std::string& file, const char* attr, hid_t mem, H5T_class_t cls) {
  h5::Handle a = open_attr(f, file, attr);
  expect_scalar(a.get(), file, attr);
  h5::Handle ft = h5::datatype(H5Aget_type(a.get()));
  if (H5Tget_class(ft.get()) != cls)
    bad(file, std::string("attribute ") + attr,
        cls == H5T_INTEGER ? "expected an integer" : "expected a number");
  T v{};
  h5::check_rc(H5Aread(a.get(), mem, &v), Kind::Input, file, std::string("attribute ") + attr,
               "cannot read");
  return v;
}

bool has_checksum(hid_t dset) {
  h5::Handle dcpl = h5::plist(H5Dget_create_plist(dset));
  unsigned flags = 0;
  std::size_t n = 0;
  unsigned cd[1] = {};
  char fname[16];
  return dcpl.valid() && H5Pget_filter_by_id2(dcpl.get(), H5Z_FILTER_FLETCHER32, &flags, &n, cd,
                                              sizeof fname, fname, nullptr) >= 0;
}

// check() adds what HDF5 found (a checksum that does not match, no memory left), if anything.
constexpr const char* kReadFailed = "read failed";

struct Opened {
  h5::Handle dset;
  std::vector<hsize_t> dims;  // full
};

// Opens obj and checks its type; its shape must be want_tail, or (N, want_tail...) if
// with_n; any_shape skips the shape check (the caller inspects dims).
Opened open_checked(hid_t f, const std::string& file, const std::string& obj, schema::Type type,
                    const std::vector<hsize_t>& want_tail, bool with_n, bool any_shape = false) {
  if (H5Lexists(f, obj.c_str(), H5P_DEFAULT) <= 0) bad(file, obj, "missing");
  Opened o;
  o.dset = h5::dataset(
      h5::check(H5Dopen2(f, obj.c_str(), H5P_DEFAULT), Kind::Input, file, obj, "cannot open"));
  h5::Handle ft = h5::datatype(H5Dget_type(o.dset.get()));
  const H5T_class_t cls = H5Tget_class(ft.get());
  const bool is_float = type == schema::Type::F32 || type == schema::Type::F64;
  bool ok = cls == (is_float ? H5T_FLOAT : H5T_INTEGER) &&
            H5Tget_size(ft.get()) == schema::type_size(type);
  if (ok && !is_float)
    ok = H5Tget_sign(ft.get()) == (type == schema::Type::I32 ? H5T_SGN_2 : H5T_SGN_NONE);
  if (!ok) bad(file, obj, std::string("expected type ") + schema::type_name(type));
  h5::Handle space = h5::dataspace(H5Dget_space(o.dset.get()));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) bad(file, obj, "cannot read the shape");
  o.dims.resize(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), o.dims.data(), nullptr);
  auto shape_str = [](const std::vector<hsize_t>& d, bool with_n) {
    std::string s = with_n ? "(N" : "(";
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (i > 0 || with_n) s.push_back(',');
      s.append(std::to_string(d[i]));
    }
    s.push_back(')');
    return s;
  };
  if (any_shape) return o;
  const std::size_t lead = with_n ? 1 : 0;
  const bool shape_ok =
      o.dims.size() == want_tail.size() + lead &&
      std::equal(want_tail.begin(), want_tail.end(), o.dims.begin() + static_cast<long>(lead));
  if (!shape_ok)
    bad(file, obj,
        "expected shape " + shape_str(want_tail, with_n) + ", got " + shape_str(o.dims, false));
  return o;
}

// Hyperslab read of rows [first, first+count) into dst.
void read_rows(const Opened& o, const std::string& file, const std::string& obj, schema::Type type,
               hsize_t first, hsize_t count, void* dst) {
  if (count == 0) return;
  std::vector<hsize_t> start(o.dims.size(), 0), cnt = o.dims;
  start[0] = first;
  cnt[0] = count;
  h5::Handle fspace = h5::dataspace(H5Dget_space(o.dset.get()));
  h5::check_rc(
      H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, cnt.data(), nullptr),
      Kind::Input, file, obj, "cannot select rows");
  h5::Handle mspace =
      h5::dataspace(H5Screate_simple(static_cast<int>(cnt.size()), cnt.data(), nullptr));
  h5::check_rc(
      H5Dread(o.dset.get(), schema::mem_type(type), mspace.get(), fspace.get(), H5P_DEFAULT, dst),
      Kind::Input, file, obj, kReadFailed);
}

template <class T>
void reject_non_finite(const std::vector<T>& v, const std::string& file, const std::string& obj,
                       std::size_t per_row, std::int64_t first) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      bad(file, obj,
          "non-finite value (NaN or Inf) in sample " +
              std::to_string(first + static_cast<std::int64_t>(i / per_row)));
}

}  // namespace

DatasetInfo read_info(const std::filesystem::path& path) {
  h5::Handle f = open_file(path);
  const std::string file = path.string();
  const hid_t r = f.get();
  DatasetInfo info;
  info.schema_version =
      read_num_attr<std::int32_t>(r, file, "schema_version", H5T_NATIVE_INT32, H5T_INTEGER);
  if (info.schema_version < kOldestReadableSchema || info.schema_version > kSchemaVersion)
    bad(file, "attribute schema_version",
        "this build reads schema versions " + std::to_string(kOldestReadableSchema) + " to " +
            std::to_string(kSchemaVersion) + ", file has " + std::to_string(info.schema_version) +
            " (regenerate the dataset)");
  info.scenario = read_string_attr(r, file, "scenario");
  if (info.scenario != "DS1" && info.scenario != "DS2" && info.scenario != "DS3")
    bad(file, "attribute scenario", "expected DS1, DS2 or DS3, got \"" + info.scenario + "\"");
  info.seed = read_num_attr<std::uint64_t>(r, file, "seed", H5T_NATIVE_UINT64, H5T_INTEGER);
  info.config = read_string_attr(r, file, "config");
  info.config_hash = read_string_attr(r, file, "config_hash");
  info.efference_version = read_string_attr(r, file, "efference_version");
  info.library_versions = read_string_attr(r, file, "library_versions");
  info.samples = read_num_attr<std::int64_t>(r, file, "samples", H5T_NATIVE_INT64, H5T_INTEGER);
  info.episode_samples =
      read_num_attr<std::int64_t>(r, file, "episode_samples", H5T_NATIVE_INT64, H5T_INTEGER);
  info.sample_period_s =
      read_num_attr<double>(r, file, "sample_period_s", H5T_NATIVE_DOUBLE, H5T_FLOAT);
  info.flow_scale = read_num_attr<float>(r, file, "flow_scale", H5T_NATIVE_FLOAT, H5T_FLOAT);
  if (info.samples < 0) bad(file, "attribute samples", "negative");
  info.collection_samples = info.samples;
  if (info.schema_version >= 3) {
    info.test_only =
        read_num_attr<std::int32_t>(r, file, "test_only", H5T_NATIVE_INT32, H5T_INTEGER) != 0;
    info.first_sample =
        read_num_attr<std::int64_t>(r, file, "first_sample", H5T_NATIVE_INT64, H5T_INTEGER);
    info.collection_samples =
        read_num_attr<std::int64_t>(r, file, "collection_samples", H5T_NATIVE_INT64, H5T_INTEGER);
    if (info.first_sample < 0 || info.first_sample + info.samples > info.collection_samples)
      bad(file, "attribute first_sample",
          "samples [" + std::to_string(info.first_sample) + ", " +
              std::to_string(info.first_sample + info.samples) +
              ") do not lie in a collection of " + std::to_string(info.collection_samples));
  }
  if (!std::isfinite(info.sample_period_s) || !(info.sample_period_s > 0))
    bad(file, "attribute sample_period_s", "expected a positive number");
  if (!std::isfinite(info.flow_scale) || !(info.flow_scale > 0))
    bad(file, "attribute flow_scale", "expected a positive number");

  Opened bg = open_checked(r, file, "/background/image_hi", schema::Type::U8, {}, false, true);
  if (bg.dims.size() != 2 || bg.dims[0] == 0 || bg.dims[1] == 0)
    bad(file, "/background/image_hi", "expected shape (H,W)");
  info.hi_height = static_cast<int>(bg.dims[0]);
  info.hi_width = static_cast<int>(bg.dims[1]);
  Opened bg_lo =
      open_checked(r, file, "/background/image", schema::Type::U8, {kImage, kImage}, false);
  // Version 5 stores every dataset with its checksum; one without was not written by us.
  const bool checksums = info.schema_version >= 5;
  const auto need_checksum = [&](const Opened& o, const std::string& obj) {
    if (checksums && !has_checksum(o.dset.get()))
      bad(file, obj, "has no checksum (every dataset of a version 5 file has one)");
  };
  need_checksum(bg, "/background/image_hi");
  need_checksum(bg_lo, "/background/image");

  // Version 2's optional fields come as a pair; either one alone is a damaged file.
  info.flow_true = H5Lexists(r, "/samples/flow_true", H5P_DEFAULT) > 0;
  if (info.flow_true != (H5Lexists(r, "/samples/flow_true_valid", H5P_DEFAULT) > 0))
    bad(file, "/samples/flow_true_valid",
        info.flow_true ? "missing (flow_true is there)" : "present without /samples/flow_true");
  // Version 4's optional direction; a file of an older version that holds it is damaged.
  info.flow_direction = H5Lexists(r, "/samples/flow_direction", H5P_DEFAULT) > 0;
  if (info.flow_direction && info.schema_version < 4)
    bad(file, "/samples/flow_direction",
        "present in a schema version " + std::to_string(info.schema_version) +
            " file (added with version 4)");
  for (const schema::Field& fld : schema::sample_fields()) {
    if (!schema::present(fld, info)) continue;
    const std::string obj = std::string("/samples/") + fld.name;
    Opened o = open_checked(r, file, obj, fld.type,
                            schema::dims(fld, info.hi_width, info.hi_height), true);
    if (static_cast<std::int64_t>(o.dims[0]) != info.samples)
      bad(file, obj,
          "holds " + std::to_string(o.dims[0]) + " samples, attribute samples says " +
              std::to_string(info.samples));
    need_checksum(o, obj);
  }
  return info;
}

void verify_checksums(const std::filesystem::path& path) {
  const DatasetInfo info = read_info(path);
  if (info.schema_version < 5) return;  // written without checksums
  h5::Handle f = open_file(path);
  const std::string file = path.string();
  std::vector<std::string> objs = {"/background/image", "/background/image_hi"};
  for (const schema::Field& fld : schema::sample_fields())
    if (schema::present(fld, info)) objs.push_back(std::string("/samples/") + fld.name);
  std::vector<unsigned char> buf;
  for (const std::string& obj : objs) {
    h5::Handle d = h5::dataset(h5::check(H5Dopen2(f.get(), obj.c_str(), H5P_DEFAULT), Kind::Input,
                                         file, obj, "cannot open"));
    h5::Handle type = h5::datatype(H5Dget_type(d.get()));
    h5::Handle space = h5::dataspace(H5Dget_space(d.get()));
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank <= 0) bad(file, obj, "cannot read the shape");
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    // Rows of the first dimension, a few MiB at a time; every chunk is read, so every
    // checksum is checked.
    std::size_t row_bytes = H5Tget_size(type.get());
    for (std::size_t i = 1; i < dims.size(); ++i) row_bytes *= dims[i];
    const hsize_t step = std::max<hsize_t>(1, (8u << 20) / std::max<std::size_t>(row_bytes, 1));
    for (hsize_t first = 0; first < dims[0]; first += step) {
      std::vector<hsize_t> start(dims.size(), 0), cnt = dims;
      start[0] = first;
      cnt[0] = std::min(step, dims[0] - first);
      buf.resize(row_bytes * cnt[0]);
      h5::check_rc(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr,
                                       cnt.data(), nullptr),
                   Kind::Input, file, obj, "cannot select rows");
      h5::Handle mspace =
          h5::dataspace(H5Screate_simple(static_cast<int>(cnt.size()), cnt.data(), nullptr));
      h5::check_rc(H5Dread(d.get(), type.get(), mspace.get(), space.get(), H5P_DEFAULT, buf.data()),
                   Kind::Input, file, obj, kReadFailed);
    }
  }
}

Background read_background(const std::filesystem::path& path) {
  const DatasetInfo info = read_info(path);
  h5::Handle f = open_file(path);
  const std::string file = path.string();
  Background b;
  b.hi_width = info.hi_width;
  b.hi_height = info.hi_height;
  b.image.resize(static_cast<std::size_t>(kImage) * kImage);
  b.image_hi.resize(static_cast<std::size_t>(info.hi_width) * info.hi_height);
  Opened o =
      open_checked(f.get(), file, "/background/image", schema::Type::U8, {kImage, kImage}, false);
  h5::check_rc(
      H5Dread(o.dset.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, b.image.data()),
      Kind::Input, file, "/background/image", kReadFailed);
  Opened h =
      open_checked(f.get(), file, "/background/image_hi", schema::Type::U8,
                   {static_cast<hsize_t>(b.hi_height), static_cast<hsize_t>(b.hi_width)}, false);
  h5::check_rc(
      H5Dread(h.dset.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, b.image_hi.data()),
      Kind::Input, file, "/background/image_hi", kReadFailed);
  return b;
}

Samples read_samples(const std::filesystem::path& path, std::int64_t first, std::int64_t count,
                     bool with_hi) {
  const DatasetInfo info = read_info(path);
  const std::string file = path.string();
  if (first < 0 || first > info.samples)
    throw InputError(file + ": first sample " + std::to_string(first) + " is outside [0, " +
                     std::to_string(info.samples) + "]");
  if (count < 0) count = info.samples - first;
  if (first + count > info.samples)
    throw InputError(file + ": samples [" + std::to_string(first) + ", " +
                     std::to_string(first + count) + ") run past the end (" +
                     std::to_string(info.samples) + " samples)");
  h5::Handle f = open_file(path);
  Samples s;
  s.count = count;
  s.hi_width = info.hi_width;
  s.hi_height = info.hi_height;
  for (const schema::Field& fld : schema::sample_fields()) {
    if ((fld.hi && !with_hi) || !schema::present(fld, info)) continue;
    const std::string obj = std::string("/samples/") + fld.name;
    const std::vector<hsize_t> tail = schema::dims(fld, info.hi_width, info.hi_height);
    Opened o = open_checked(f.get(), file, obj, fld.type, tail, true);
    const std::size_t per = schema::values_per_sample(fld, info.hi_width, info.hi_height);
    schema::resize_field(s, fld, per * static_cast<std::size_t>(count));
    read_rows(o, file, obj, fld.type, static_cast<hsize_t>(first), static_cast<hsize_t>(count),
              schema::data(s, fld));
  }
  reject_non_finite(s.joints, file, "/samples/joints", kJoints, first);
  reject_non_finite(s.commands, file, "/samples/commands", kJoints, first);
  reject_non_finite(s.flow, file, "/samples/flow", kImage * kImage, first);
  reject_non_finite(s.time, file, "/samples/time", 1, first);
  reject_non_finite(s.marker_visible, file, "/samples/marker_visible", kMarkers, first);
  reject_non_finite(s.flow_true, file, "/samples/flow_true", 2 * kImage * kImage, first);
  // atan2's range; NaN fails the comparison too.
  for (std::size_t i = 0; i < s.flow_direction.size(); ++i)
    if (!(std::abs(s.flow_direction[i]) <= std::numbers::pi_v<float>))
      bad(file, "/samples/flow_direction",
          "value " + std::to_string(s.flow_direction[i]) + " in sample " +
              std::to_string(first + static_cast<std::int64_t>(i / (kImage * kImage))) +
              " (expected radians in [-pi, pi])");
  auto sample_of = [first](std::size_t cell) {
    return std::to_string(first + static_cast<std::int64_t>(cell / (kImage * kImage)));
  };
  for (std::size_t i = 0; i < s.flow_true_valid.size(); ++i) {
    if (s.flow_true_valid[i] > 1)
      bad(file, "/samples/flow_true_valid",
          "value " + std::to_string(s.flow_true_valid[i]) + " in sample " + sample_of(i) +
              " (expected 0 or 1)");
    if (!s.flow_true_valid[i] && (s.flow_true[2 * i] != 0.0f || s.flow_true[2 * i + 1] != 0.0f))
      bad(file, "/samples/flow_true",
          "non-zero motion in a cell marked invalid, sample " + sample_of(i));
  }
  for (std::size_t i = 0; i < s.source.size(); ++i)
    if (s.source[i] > 2)
      bad(file, "/samples/source",
          "value " + std::to_string(s.source[i]) + " in sample " +
              std::to_string(first + static_cast<std::int64_t>(i / (kImage * kImage))) +
              " (expected 0 static, 1 arm, 2 ball)");
  return s;
}

}  // namespace efference::data
