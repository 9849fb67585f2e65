#pragma once
// End-of-epoch checkpoint of one run: enough to continue it bit for bit.
//
// Binary file, little-endian (x86 and arm64 hosts), written atomically:
//   "EFFCKPT\n"  8 bytes magic
//   u32 version (kCheckpointVersion), u32 0x01020304 (byte-order check)
//   u64 payload size P
//   payload (P bytes): strings are u64 length + bytes, vectors u64 count + elements
//     str config_hash, u64 run_seed, u64 layout_hash, i32 experiment, i32 run,
//     i32 phase, i32 epoch (the last completed epoch), u64 adam_step,
//     f64 lr, beta1, beta2, eps, f32[] params, f32[] m, f32[] v,
//     u64 rows, each: i32 experiment, phase, run, epoch, str condition, str metric, f64 value
//   u64 FNV-1a of the payload
// Binary rather than HDF5 so one checkpoint is one write() of one buffer and the trainer has
// no HDF5 dependency. RNG state: every random stream of a run derives from (run seed, phase,
// epoch, batch) by hashing (shuffle order, dropout masks), so the run seed and the epoch
// position are the whole RNG state.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "metrics/metrics.hpp"

namespace efference::train {

using metrics::MetricRow;

inline constexpr std::uint32_t kCheckpointVersion = 1;

struct Checkpoint {
  std::string config_hash;
  std::uint64_t run_seed = 0;
  std::uint64_t layout_hash = 0;  // of the model's tensor names and sizes
  int experiment = 0, run = 0;
  int phase = 0, epoch = 0;  // last completed
  std::uint64_t adam_step = 0;
  double lr = 0, beta1 = 0, beta2 = 0, eps = 0;
  std::vector<float> params, m, v;  // m, v empty: weights alone (loop.hpp, epoch_weights_path)
  std::vector<MetricRow> metrics;   // every row written so far
};

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c);
// Throws InputError naming the file for a wrong magic, version, size, truncation or checksum.
Checkpoint read_checkpoint(const std::filesystem::path& path);

}  // namespace efference::train
