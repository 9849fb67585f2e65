#pragma once
// One HDF5 file per dataset; schema in datasets/SCHEMA.md (kSchemaVersion). Writing goes
// to a temporary name and is renamed on close(): a killed generation leaves no file that
// looks complete.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "robot/robot.hpp"

namespace efference::data {

inline constexpr int kSchemaVersion = 5;
// Version 1 is version 2 without the optional /samples/flow_true: still read, as a file
// generated with dataset.flow_true = false; version 3 is version 4 without the optional
// /samples/flow_direction.
inline constexpr int kOldestReadableSchema = 1;
// The trainer needs version 3's attributes (a file's test part depends on them).
inline constexpr int kOldestTrainableSchema = 3;
using robot::kImage;
using robot::kJoints;
inline constexpr int kMarkers = 9;

struct DatasetInfo {
  int schema_version = kSchemaVersion;
  std::string scenario;  // "DS1" | "DS2" | "DS3"
  std::uint64_t seed = 0;
  std::string config;             // the full effective job text
  std::string config_hash;        // 16 hex digits
  std::string efference_version;  // version + git revision
  std::string library_versions;
  std::int64_t samples = 0;
  int hi_width = 0, hi_height = 0;
  // Root attributes too:
  std::int64_t episode_samples = 0;  // samples per independent episode
  double sample_period_s = 0.0;      // time between frames i and i+1
  float flow_scale = 0.0f;           // the flow magnitude was divided by this
  // Added with schema version 2: the file holds /samples/flow_true and flow_true_valid.
  bool flow_true = false;
  // Added with schema version 3: the file holds samples [first_sample, first_sample +
  // samples) of a collection of collection_samples, and with test_only only its test part
  // (data/split.hpp). Older files: 0, samples, false.
  std::int64_t first_sample = 0;
  std::int64_t collection_samples = 0;
  bool test_only = false;
  // Added with schema version 4: the file holds /samples/flow_direction.
  bool flow_direction = false;
};

// A contiguous block of samples, row-major arrays as in the schema.
struct Samples {
  std::int64_t count = 0;
  int hi_width = 0, hi_height = 0;
  std::vector<std::uint8_t> image;     // (N,32,32)
  std::vector<std::uint8_t> image_hi;  // (N,H,W) frame i+1; empty if not loaded
  std::vector<float> joints;           // (N,16) degrees
  std::vector<float> commands;         // (N,16) degrees
  std::vector<float> flow;             // (N,32,32)
  std::vector<double> time;            // (N) seconds
  std::vector<float> marker_visible;   // (N,9)
  std::vector<std::uint8_t> source;    // (N,32,32) 0 static, 1 arm, 2 ball
  std::vector<std::int32_t> episode;   // (N) episode index (added by the data module)
  // Schema version 2, only in files generated with [dataset] flow_true (else empty):
  std::vector<float> flow_true;               // (N,32,32,2) true motion (u, v), 32x32 pixels
  std::vector<std::uint8_t> flow_true_valid;  // (N,32,32) 1 observable, 0 (motion 0) not
  // Schema version 4, only in files generated with [flow] direction (else empty):
  std::vector<float> flow_direction;  // (N,32,32) radians in [-pi, pi], 0 where no motion
  void append(const Samples& other);
  // Sizes every array for n samples (image_hi only if with_hi, the flow_true arrays only
  // if with_flow_true, flow_direction only if with_direction); contents unspecified.
  void resize(std::int64_t n, int hi_w, int hi_h, bool with_hi = true, bool with_flow_true = false,
              bool with_direction = false);
};

struct Background {
  int hi_width = 0, hi_height = 0;
  std::vector<std::uint8_t> image;     // (32,32)
  std::vector<std::uint8_t> image_hi;  // (H,W)
};

// A lower bound of the bytes a file of `samples` rows described by `info` takes on disk
// (compression included), for checking the free space before generating.
std::uint64_t min_file_bytes(const DatasetInfo& info, std::int64_t samples, int deflate_level);

struct WriterOptions {
  int deflate_level = 4;  // 0..9; shuffle is always on
  int chunk_samples = 0;  // rows per chunk of /samples/*; 0 = about 1 MiB of image_hi
};

// Streaming writer: samples appended in order, chunked and compressed. Blocks are staged
// so that every chunk is written once, whole: the file's bytes depend only on the
// samples, not on how they were split into blocks.
class DatasetWriter {
 public:
  // Checks that the directory is writable (IoError) before creating anything.
  DatasetWriter(const std::filesystem::path& path, const DatasetInfo& info,
                const Background& background);
  DatasetWriter(const std::filesystem::path& path, const DatasetInfo& info,
                const Background& background, const WriterOptions& options);
  ~DatasetWriter();  // without close(): the temporary is removed
  void append(const Samples& block);
  // Rows [skip, block.count) of the block only (a test-only file's first episode).
  void append(const Samples& block, std::int64_t skip);
  void close();                          // writes the sample count, flushes, renames into place
  std::int64_t samples_written() const;  // appended so far (staged or on disk)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Records the HDF5 library version with core's register_library_version (the writer does
// it too; call it before capturing library_versions() so every file of a process agrees).
void register_hdf5_version();

// Throws InputError naming the file and field if the schema version, a shape or an
// attribute is not as expected, or if a float field holds NaN/Inf.
DatasetInfo read_info(const std::filesystem::path& path);
Background read_background(const std::filesystem::path& path);
// Reads every chunk of every dataset, so HDF5 checks each one's Fletcher32 checksum (schema
// version 5; older files have none and pass): InputError naming the dataset whose bytes
// changed after it was written.
void verify_checksums(const std::filesystem::path& path);
// Samples [first, first+count) (count < 0: to the end). image_hi only if with_hi.
Samples read_samples(const std::filesystem::path& path, std::int64_t first = 0,
                     std::int64_t count = -1, bool with_hi = false);

}  // namespace efference::data
