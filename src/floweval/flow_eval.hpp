#pragma once
// `efference flow-eval`: the optical-flow estimators against the simulator's true motion
// (/samples/flow_true, datasets/SCHEMA.md), per source of the motion (the /samples/source
// classes: static, arm, ball) over a file's test part. The paper could only argue that the
// binarised Farneback magnitude "introduces an additional error"; with the truth we can
// measure it, for Farneback (the training target) and for the variational flow (src/flow).
//
// The accumulators below take plain arrays, so they are tested on hand-made fields; evaluate()
// feeds them from a file.
#include <array>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>
#include "nn/model.hpp"

namespace efference::floweval {

inline constexpr int kSide = 32;  // the network image, where the target and the truth live
inline constexpr int kCells = kSide * kSide;
// Groups of cells: the three /samples/source classes, then all cells together.
inline constexpr int kGroups = 4;
const char* group_name(int g);  // "static", "arm", "ball", "all"

// One estimator's sums over the valid cells (flow_true_valid = 1) of one group. Motions are
// in 32x32 pixels; "moving" means magnitude / flow_scale > threshold, the attenuation's
// binarisation of the target.
struct GroupStats {
  std::int64_t cells = 0;
  double epe_sum = 0;        // |(u, v) - truth|, only for estimators with vectors
  double mag_err_sum = 0;    // ||(u, v)| - |truth||
  double magnitude_sum = 0;  // |(u, v)|
  double true_magnitude_sum = 0;
  std::int64_t est_moving = 0, true_moving = 0, both_moving = 0;

  double epe() const { return cells ? epe_sum / static_cast<double>(cells) : 0.0; }
  double magnitude_error() const { return cells ? mag_err_sum / static_cast<double>(cells) : 0.0; }
  // Intersection over union of the two binarised masks; none where neither marks a cell.
  std::optional<double> iou() const;
};

// Where Farneback's border artifact would show in a real target: the mean estimated
// magnitude on valid static cells (true motion 0) of the right column, the bottom row and
// the interior (cells not on any edge).
struct StaticEdges {
  enum { kRight, kBottom, kInterior, kParts };
  std::array<std::int64_t, kParts> cells{}, moving{};
  std::array<double, kParts> magnitude_sum{};
};

struct EstimatorStats {
  std::string name;
  bool has_vectors = true;  // false for the stored target (a magnitude only)
  std::array<GroupStats, kGroups> groups{};
  StaticEdges static_edges;
};

// The truth of one sample: (32,32,2) motion, (32,32) validity and source class.
struct Truth {
  const float* uv = nullptr;
  const std::uint8_t* valid = nullptr;
  const std::uint8_t* source = nullptr;
};

// One estimate of one sample: target = |flow| / flow_scale as /samples/flow stores it
// (required); u, v in 32x32 pixels (both or neither).
struct Estimate {
  const float* target = nullptr;
  const float* u = nullptr;
  const float* v = nullptr;
};

void accumulate(const Truth& truth, const Estimate& est, float flow_scale, float threshold,
                EstimatorStats& out);

// An estimator run on a frame and itself, where the true flow is zero everywhere: per row and
// per column of the 32x32 image the sum of the magnitudes (pixels) and the count above the
// threshold, over all frames.
struct BorderStats {
  std::int64_t frames = 0;
  std::int64_t frames_nonzero = 0;  // frames with any non-zero magnitude
  std::array<double, kSide> column_sum{}, row_sum{};
  std::array<std::int64_t, kSide> column_moving{}, row_moving{};
  double interior_sum = 0;  // cells off every edge
  std::int64_t interior_moving = 0;
  double max = 0;

  // Mean magnitude of column x (row y) over its cells of every frame.
  double column_mean(int x) const;
  double row_mean(int y) const;
  double interior_mean() const;
  double column_moving_fraction(int x) const;
  double row_moving_fraction(int y) const;
  double interior_moving_fraction() const;
};

// target: |flow(frame, frame)| / flow_scale.
void accumulate_border(const float* target, float flow_scale, float threshold, BorderStats& out);

struct Options {
  std::int64_t max_samples = -1;                  // the first N of the test part; < 0: all of it
  float threshold = nn::kReferenceMaskThreshold;  // the masks' (a job's detect.threshold)
};

struct Report {
  std::string file, scenario, stored_method;  // stored_method: the file's [flow] method
  bool test_only = false;
  std::int64_t first = 0, samples = 0;  // the rows evaluated: [first, first + samples)
  std::int64_t file_samples = 0;
  float flow_scale = 0, threshold = 0;
  // Stored target, Farneback recomputed with the file's [flow] settings, variational flow
  // recomputed from the stored 32x32 images, in that order.
  std::vector<EstimatorStats> estimators;
  // Samples whose recomputed target of the stored method equals /samples/flow bit for bit
  // (the file's settings and this build reproduce the stored target).
  std::int64_t stored_reproduced = 0;
  // Frame i+1 at 32x32 is the area-downsampled /samples/image_hi[i]; where sample i+1 of
  // the same episode is in the file it is also /samples/image[i+1]: pairs checked, and
  // pairs that differ (should be 0).
  std::int64_t next_frame_checked = 0, next_frame_mismatch = 0;
  BorderStats farneback_border, variational_border;
  // CHOLMOD solves of the variational flow on the real pairs, and the largest relative
  // residual ||Ax - b|| / ||b|| among them.
  std::int64_t variational_solves = 0;
  double variational_max_residual = 0;
  double seconds = 0;
};

// Reads `file` (which must hold /samples/flow_true: InputError naming the file otherwise)
// and evaluates its test part (data::part_range). Deterministic: one thread.
Report evaluate(const std::filesystem::path& file, const Options& options = {});

nlohmann::ordered_json to_json(const Report& r);
std::string to_text(const Report& r);

}  // namespace efference::floweval
