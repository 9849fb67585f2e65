// Streaming HDF5 writer. Rows are staged per field and written a whole chunk at a time, so
// no compressed chunk is ever read back and rewritten, and the bytes on disk depend only on
// the sample values (not on block sizes or thread counts). Object timestamps are off.
#include <unistd.h>

#include <algorithm>
#include <cstring>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "data/dataset.hpp"
#include "data/hdf5_util.hpp"
#include "data/schema.hpp"

namespace efference::data {
namespace {

using h5::Kind;

std::string hdf5_version() {
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  return std::to_string(maj) + "." + std::to_string(min) + "." + std::to_string(rel);
}

void write_attr(hid_t obj, const std::string& file, const char* name, hid_t type,
                const void* value) {
  h5::Handle space = h5::dataspace(H5Screate(H5S_SCALAR));
  h5::Handle a =
      h5::attribute(h5::check(H5Acreate2(obj, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                              Kind::Io, file, std::string("attribute ") + name, "cannot create"));
  h5::check_rc(H5Awrite(a.get(), type, value), Kind::Io, file, std::string("attribute ") + name,
               "cannot write");
}

void write_attr_string(hid_t obj, const std::string& file, const char* name,
                       const std::string& value) {
  h5::Handle t = h5::vlen_string_type();
  const char* p = value.c_str();
  write_attr(obj, file, name, t.get(), &p);
}

h5::Handle no_times_plist(hid_t cls) {
  h5::Handle p = h5::plist(H5Pcreate(cls));
  H5Pset_obj_track_times(p.get(), false);
  return p;
}

}  // namespace

void register_hdf5_version() { register_library_version("hdf5", hdf5_version()); }

std::uint64_t min_file_bytes(const DatasetInfo& info, std::int64_t samples, int deflate_level) {
  std::uint64_t per_sample = 0;
  for (const schema::Field& f : schema::sample_fields())
    if (schema::present(f, info))
      per_sample +=
          schema::values_per_sample(f, info.hi_width, info.hi_height) * schema::type_size(f.type);
  // Deflate shrinks the rendered images and flows about 10x (DS1 at level 1: about 8 kB a
  // sample of 83 kB); 40x is a bound no scenario comes near.
  if (deflate_level > 0) per_sample /= 40;
  return per_sample * static_cast<std::uint64_t>(std::max<std::int64_t>(samples, 0));
}

struct DatasetWriter::Impl {
  struct Column {
    const schema::Field* field;
    std::vector<hsize_t> dims;  // per sample
    std::size_t row_bytes;
    hsize_t chunk_rows;
    h5::Handle dset;
    std::vector<unsigned char> pending;  // staged rows, fewer than chunk_rows after a flush
    hsize_t rows_on_disk = 0;
  };

  std::string name;  // the target path, for messages
  AtomicFile atomic;
  DatasetInfo info;
  h5::Handle file;
  std::vector<Column> columns;
  std::int64_t appended = 0;
  bool closed = false;

  Impl(const std::filesystem::path& path, const DatasetInfo& i)
      : name(path.string()), atomic(path), info(i) {}

  void write_rows(Column& c, const unsigned char* bytes, hsize_t rows) {
    if (rows == 0) return;
    const std::string obj = std::string("/samples/") + c.field->name;
    std::vector<hsize_t> total{c.rows_on_disk + rows}, start{c.rows_on_disk}, count{rows};
    for (hsize_t d : c.dims) {
      total.push_back(d);
      start.push_back(0);
      count.push_back(d);
    }
    h5::check_rc(H5Dset_extent(c.dset.get(), total.data()), Kind::Io, name, obj, "cannot extend");
    h5::Handle fspace = h5::dataspace(H5Dget_space(c.dset.get()));
    h5::check_rc(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr,
                                     count.data(), nullptr),
                 Kind::Io, name, obj, "cannot select rows");
    h5::Handle mspace =
        h5::dataspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr));
    h5::check_rc(H5Dwrite(c.dset.get(), schema::mem_type(c.field->type), mspace.get(), fspace.get(),
                          H5P_DEFAULT, bytes),
                 Kind::Io, name, obj, "write failed (disk full?)");
    c.rows_on_disk += rows;
  }

  // Closing an HDF5 file flushes its metadata. After a write failed on a full disk that
  // flush fails too, HDF5 keeps the file half-open, and its cleanup at exit then crashes on
  // it (SIGSEGV in H5F__close_cb). The temporary is discarded anyway: emptying it first gives
  // the flush room, so every handle closes.
  void abandon() {
    for (Column& c : columns) c.pending.clear();
    if (::ftruncate(atomic.fd(), 0) != 0) return;  // nothing to free
  }

  // Writes every whole chunk staged in c (all of it if `all`).
  void flush(Column& c, bool all) {
    const hsize_t staged = c.pending.size() / c.row_bytes;
    const hsize_t rows = all ? staged : staged / c.chunk_rows * c.chunk_rows;
    write_rows(c, c.pending.data(), rows);
    c.pending.erase(c.pending.begin(), c.pending.begin() + static_cast<long>(rows * c.row_bytes));
  }
};

DatasetWriter::DatasetWriter(const std::filesystem::path& path, const DatasetInfo& info,
                             const Background& background)
    : DatasetWriter(path, info, background, WriterOptions{}) {}

DatasetWriter::DatasetWriter(const std::filesystem::path& path, const DatasetInfo& info,
                             const Background& background, const WriterOptions& options) {
  h5::silence_errors();
  const std::string name = path.string();
  if (info.hi_width <= 0 || info.hi_height <= 0 || background.hi_width != info.hi_width ||
      background.hi_height != info.hi_height)
    throw InputError(name + ": detection resolution of info and background disagree");
  const std::size_t hi_px = static_cast<std::size_t>(info.hi_width) * info.hi_height;
  if (background.image.size() != static_cast<std::size_t>(kImage) * kImage ||
      background.image_hi.size() != hi_px)
    throw InputError(name + ": background arrays do not have the expected sizes");
  if (options.deflate_level < 0 || options.deflate_level > 9 || options.chunk_samples < 0)
    throw InputError(name + ": deflate level must be 0..9 and chunk_samples >= 0");

  impl_ = std::make_unique<Impl>(path, info);  // checks the directory is writable
  Impl& m = *impl_;
  const std::string tmp = m.atomic.temp_path().string();
  h5::Handle fcpl = h5::plist(H5Pcreate(H5P_FILE_CREATE));
  // Through the descriptor the temporary was created with (O_EXCL | O_NOFOLLOW): the name in
  // the directory could be replaced meanwhile, the descriptor cannot.
  m.file = h5::file(
      h5::check(H5Fcreate(m.atomic.open_name().c_str(), H5F_ACC_TRUNC, fcpl.get(), H5P_DEFAULT),
                Kind::Io, name, "file", "cannot create " + tmp));
  const hid_t root = m.file.get();

  register_hdf5_version();
  const std::int32_t sv = kSchemaVersion;
  write_attr(root, name, "schema_version", H5T_STD_I32LE, &sv);
  write_attr_string(root, name, "scenario", info.scenario);
  write_attr(root, name, "seed", H5T_STD_U64LE, &info.seed);
  write_attr_string(root, name, "config", info.config);
  write_attr_string(root, name, "config_hash", info.config_hash);
  write_attr_string(root, name, "efference_version", info.efference_version);
  write_attr_string(root, name, "library_versions",
                    info.library_versions.empty() ? library_versions() : info.library_versions);
  write_attr(root, name, "episode_samples", H5T_STD_I64LE, &info.episode_samples);
  write_attr(root, name, "sample_period_s", H5T_IEEE_F64LE, &info.sample_period_s);
  write_attr(root, name, "flow_scale", H5T_IEEE_F32LE, &info.flow_scale);
  const std::int32_t test_only = info.test_only ? 1 : 0;
  write_attr(root, name, "test_only", H5T_STD_I32LE, &test_only);
  write_attr(root, name, "first_sample", H5T_STD_I64LE, &info.first_sample);

  h5::Handle gcpl = no_times_plist(H5P_GROUP_CREATE);
  h5::Handle bg =
      h5::group(h5::check(H5Gcreate2(root, "background", H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                          Kind::Io, name, "/background", "cannot create group"));
  h5::Handle samples =
      h5::group(h5::check(H5Gcreate2(root, "samples", H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                          Kind::Io, name, "/samples", "cannot create group"));

  // Background: two small fixed-size datasets, each one chunk with its checksum.
  auto write_fixed = [&](const char* obj, const std::vector<hsize_t>& dims,
                         const std::vector<std::uint8_t>& v) {
    h5::Handle space =
        h5::dataspace(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
    h5::Handle dcpl = no_times_plist(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl.get(), static_cast<int>(dims.size()), dims.data());
    H5Pset_fletcher32(dcpl.get());
    h5::Handle d = h5::dataset(h5::check(
        H5Dcreate2(bg.get(), obj, H5T_STD_U8LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
        Kind::Io, name, std::string("/background/") + obj, "cannot create"));
    h5::check_rc(H5Dwrite(d.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
                 Kind::Io, name, std::string("/background/") + obj, "write failed");
  };
  write_fixed("image", {kImage, kImage}, background.image);
  write_fixed("image_hi",
              {static_cast<hsize_t>(info.hi_height), static_cast<hsize_t>(info.hi_width)},
              background.image_hi);

  for (const schema::Field& f : schema::sample_fields()) {
    if (!schema::present(f, info)) continue;
    Impl::Column c;
    c.field = &f;
    c.dims = schema::dims(f, info.hi_width, info.hi_height);
    c.row_bytes =
        schema::values_per_sample(f, info.hi_width, info.hi_height) * schema::type_size(f.type);
    // About 1 MiB per chunk: large enough for deflate, small enough to stage.
    c.chunk_rows = options.chunk_samples > 0
                       ? static_cast<hsize_t>(options.chunk_samples)
                       : std::clamp<hsize_t>((1u << 20) / c.row_bytes, 1, 4096);
    std::vector<hsize_t> cur{0}, max{H5S_UNLIMITED}, chunk{c.chunk_rows};
    for (hsize_t d : c.dims) {
      cur.push_back(d);
      max.push_back(d);
      chunk.push_back(d);
    }
    h5::Handle space =
        h5::dataspace(H5Screate_simple(static_cast<int>(cur.size()), cur.data(), max.data()));
    h5::Handle dcpl = no_times_plist(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
    if (options.deflate_level > 0) {
      H5Pset_shuffle(dcpl.get());
      H5Pset_deflate(dcpl.get(), static_cast<unsigned>(options.deflate_level));
    }
    // Last in the pipeline: the checksum covers the chunk as stored, and the reader's
    // H5Dread fails on a chunk whose bytes changed.
    H5Pset_fletcher32(dcpl.get());
    const std::string obj = std::string("/samples/") + f.name;
    c.dset = h5::dataset(h5::check(H5Dcreate2(samples.get(), f.name, schema::file_type(f.type),
                                              space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                                   Kind::Io, name, obj, "cannot create"));
    m.columns.push_back(std::move(c));
  }
}

DatasetWriter::~DatasetWriter() {
  // Without close(): handles close, then AtomicFile removes the temporary.
  if (!impl_) return;
  if (!impl_->closed) impl_->abandon();
  impl_->columns.clear();
  impl_->file.reset();
}

void DatasetWriter::append(const Samples& block) { append(block, 0); }

void DatasetWriter::append(const Samples& block, std::int64_t skip) {
  Impl& m = *impl_;
  if (skip < 0 || skip > block.count)
    throw InputError(m.name + ": cannot skip " + std::to_string(skip) + " rows of a block of " +
                     std::to_string(block.count));
  if (m.closed) throw IoError(m.name + ": append after close");
  if (block.count == 0) return;
  const bool hi_ok = block.hi_width == m.info.hi_width && block.hi_height == m.info.hi_height;
  for (Impl::Column& c : m.columns) {
    const std::size_t bytes = static_cast<std::size_t>(block.count) * c.row_bytes;
    const std::size_t have = schema::byte_size(block, *c.field);
    if (have != bytes || (c.field->hi && !hi_ok))
      throw InputError(m.name + ": /samples/" + c.field->name + ": block of " +
                       std::to_string(block.count) + " samples holds " + std::to_string(have) +
                       " bytes, expected " + std::to_string(bytes));
  }
  for (const schema::Field& f : schema::sample_fields())
    if (!schema::present(f, m.info) && schema::byte_size(block, f) != 0)
      throw InputError(m.name + ": /samples/" + f.name +
                       ": the block carries it, the file was opened without it");
  for (Impl::Column& c : m.columns) {
    const auto* p = static_cast<const unsigned char*>(schema::data(block, *c.field)) +
                    static_cast<std::size_t>(skip) * c.row_bytes;
    c.pending.insert(c.pending.end(), p, p + static_cast<long>(block.count - skip) * c.row_bytes);
    m.flush(c, false);
  }
  m.appended += block.count - skip;
}

std::int64_t DatasetWriter::samples_written() const { return impl_->appended; }

void DatasetWriter::close() {
  Impl& m = *impl_;
  if (m.closed) return;
  for (Impl::Column& c : m.columns) m.flush(c, true);
  write_attr(m.file.get(), m.name, "samples", H5T_STD_I64LE, &m.appended);
  // A whole collection unless the caller said it writes a part of a larger one.
  const std::int64_t collection =
      m.info.collection_samples > 0 ? m.info.collection_samples : m.info.first_sample + m.appended;
  write_attr(m.file.get(), m.name, "collection_samples", H5T_STD_I64LE, &collection);
  // Flush while every dataset is still open: a dataset's close writes its cached chunks, and
  // one that fails there (disk full) is left half-closed, out of reach of abandon().
  h5::check_rc(H5Fflush(m.file.get(), H5F_SCOPE_GLOBAL), Kind::Io, m.name, "file",
               "flush failed (disk full?)");
  m.columns.clear();
  h5::check_rc(m.file.close(), Kind::Io, m.name, "file", "close failed");
  m.atomic.commit();
  m.closed = true;
}

}  // namespace efference::data
