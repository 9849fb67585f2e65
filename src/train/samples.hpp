#pragma once
// The trainer's in-memory data: a scaled sample set, the train/test split, per-epoch
// shuffling (with replay of earlier phases' sets) and batch assembly. Nothing here reads files
// (loader.hpp does), so it is tested on arrays.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "nn/model.hpp"
#include "robot/robot.hpp"

namespace efference::train {

using robot::kJoints;
using robot::kPixels;

enum class Scaling {
  Limits,   // joints and commands by the joint limits: fixed, no data enters the scaler
  AsCoded,  // the authors' MinMaxScaler refit on each set (train part and test part alike)
};
Scaling parse_scaling(const std::string& s);  // "limits" | "as-coded"
std::string to_string(Scaling s);

// Images stay uint8 (divided by 255 when a batch is assembled: a quarter of the memory);
// joints and commands are scaled in place once loaded.
struct SampleSet {
  std::int64_t count = 0;
  std::vector<std::uint8_t> image;  // (N,32,32) 0..255
  std::vector<float> joints;        // (N,16) degrees, then scaled
  std::vector<float> commands;      // (N,16) degrees, then scaled
  std::vector<float> flow;          // (N,32,32)
  // (N,32,32) /samples/source (0 static, 1 arm, 2 ball), or empty: the loader keeps it for
  // test parts only, where evaluation splits the error by what moved.
  std::vector<std::uint8_t> source;
  bool has_source() const { return count > 0 && !source.empty(); }
  void resize(std::int64_t n, bool with_source = false);
  void append(const SampleSet& other);
};

// Per-column affine map x' = (x - lo) / (hi - lo); a column with hi == lo maps to 0 (as
// sklearn's MinMaxScaler does).
struct MinMax {
  robot::JointVector lo{}, hi{};
  static MinMax limits();
  static MinMax fit(std::span<const float> rows, std::int64_t count);  // (count,16)
  void apply(std::span<float> rows) const;
};

// Scales joints and commands of `set` as `scaling` says (as-coded fits on `set` itself).
void scale_inputs(SampleSet& set, Scaling scaling);

// Deterministic permutation of [0, n) for one epoch of one phase of a run.
std::vector<std::int64_t> epoch_permutation(std::int64_t n, std::uint64_t run_seed, int phase,
                                            int epoch);

// One sample of an epoch's order: the set it comes from and its index there.
struct SampleRef {
  const SampleSet* set = nullptr;
  std::int64_t index = 0;
  bool operator==(const SampleRef&) const = default;
};

// The sets replay draws from in phase `phase` (train.replay, job.hpp): the training sets of
// phases 0..phase-1 other than phase's own, each once however many phases trained on it,
// in order of first appearance. Sets are told apart by address (the loader gives phases that
// name the same datasets one set).
std::vector<const SampleSet*> replay_pool(std::span<const SampleSet* const> phases, int phase);

// Of an epoch's n samples, how many replay takes from the pool: floor(replay * n), below n.
std::int64_t replay_count(std::int64_t n, double replay);

// The training order of one epoch of phase `phase`: as many samples as the phase's set
// holds. With replay 0, or nothing in the pool, that set in epoch_permutation()'s order.
// Otherwise the first n - r of that permutation (r = replay_count) and r samples drawn
// uniformly, with replacement, from all of the pool's samples (Rng (run seed, "replay",
// {phase, epoch})), the n shuffled together by the same generator. Depends on nothing but
// its arguments, so a resumed run or another thread count draws the same order.
std::vector<SampleRef> epoch_order(std::span<const SampleSet* const> phases, int phase,
                                   double replay, std::uint64_t run_seed, int epoch);

// Contiguous, scaled batch buffers and the nn::Batch view of them.
class BatchBuffer {
 public:
  explicit BatchBuffer(int capacity);
  // Copies samples idx[0..k) of `set`, images / 255; the source map if the set has one.
  nn::Batch gather(const SampleSet& set, std::span<const std::int64_t> idx);
  // The same for samples of several sets; the source map if every sample's set has one.
  nn::Batch gather(std::span<const SampleRef> refs);
  // Copies the contiguous range [first, first+k).
  nn::Batch range(const SampleSet& set, std::int64_t first, int k);

 private:
  void check_capacity(std::size_t k) const;
  void copy(std::size_t b, const SampleSet& set, std::int64_t index);
  nn::Batch view(std::size_t k, bool with_source) const;

  int capacity_;
  std::vector<float> image_, joints_, commands_, flow_;
  std::vector<std::uint8_t> source_;
};

}  // namespace efference::train
