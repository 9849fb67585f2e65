#pragma once
// CONTRACT (written before the implementation; the data module implements it and may add
// to it, but the trainer and attenuation code against exactly this).
//
// One HDF5 file per dataset; schema in datasets/SCHEMA.md (kSchemaVersion). Writing goes
// to a temporary name and is renamed on close(): a killed generation leaves no file that
// looks complete.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace efference::data {

inline constexpr int kSchemaVersion = 1;
inline constexpr int kImage = 32;
inline constexpr int kJoints = 16;
inline constexpr int kMarkers = 9;

struct DatasetInfo {
  int schema_version = kSchemaVersion;
  std::string scenario;           // "DS1" | "DS2" | "DS3"
  std::uint64_t seed = 0;
  std::string config;             // the full effective job text
  std::string config_hash;        // 16 hex digits
  std::string efference_version;  // version + git revision
  std::string library_versions;
  std::int64_t samples = 0;
  int hi_width = 0, hi_height = 0;
};

// A contiguous block of samples, row-major arrays as in the schema.
struct Samples {
  std::int64_t count = 0;
  int hi_width = 0, hi_height = 0;
  std::vector<std::uint8_t> image;      // (N,32,32)
  std::vector<std::uint8_t> image_hi;   // (N,H,W) frame i+1; empty if not loaded
  std::vector<float> joints;            // (N,16) degrees
  std::vector<float> commands;          // (N,16) degrees
  std::vector<float> flow;              // (N,32,32)
  std::vector<double> time;             // (N) seconds
  std::vector<float> marker_visible;    // (N,9)
  std::vector<std::uint8_t> source;     // (N,32,32) 0 static, 1 arm, 2 ball
  void append(const Samples& other);
};

struct Background {
  int hi_width = 0, hi_height = 0;
  std::vector<std::uint8_t> image;     // (32,32)
  std::vector<std::uint8_t> image_hi;  // (H,W)
};

// Streaming writer: samples appended in order, chunked and compressed.
class DatasetWriter {
 public:
  DatasetWriter(const std::filesystem::path& path, const DatasetInfo& info,
                const Background& background);
  ~DatasetWriter();  // without close(): the temporary is removed
  void append(const Samples& block);
  void close();  // writes the sample count, flushes, renames into place

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Throws InputError naming the file and field if the schema version, a shape or an
// attribute is not as expected, or if a float field holds NaN/Inf.
DatasetInfo read_info(const std::filesystem::path& path);
Background read_background(const std::filesystem::path& path);
// Samples [first, first+count) (count < 0: to the end). image_hi only if with_hi.
Samples read_samples(const std::filesystem::path& path, std::int64_t first = 0,
                     std::int64_t count = -1, bool with_hi = false);

}  // namespace efference::data
