#pragma once
// The benchmark behind `efference bench flow`: frames per second of the two optical-flow
// estimators on one thread, at the network's 32x32 and at the 320x240 detection resolution:
// OpenCV Farneback with the dataset's parameters (datasets/SCHEMA.md) and the variational
// (Horn-Schunck on CHOLMOD) estimator. The frames are a synthetic texture and the same texture
// shifted by a known amount, scaled with the image so both sizes see the same motion.
#include <string>
#include <vector>

namespace efference::floweval {

// The motion at 32x32, in pixels; larger images see it scaled by width / 32.
inline constexpr double kShiftX = 0.6, kShiftY = -0.4;

struct FlowBenchRow {
  int width, height;
  const char* estimator;
  long long frames;
  double seconds;
  double first_frame_s;    // includes the variational solver's one-off ordering per size
  double magnitude_error;  // mean |estimated - true| magnitude off the border, pixels
};

// Each estimator at each size for at least `min_s` seconds after one timed first frame.
std::vector<FlowBenchRow> bench_flow(double min_s);
std::string flow_bench_json(const std::vector<FlowBenchRow>& rows);  // one line
std::string flow_bench_text(const std::vector<FlowBenchRow>& rows);

}  // namespace efference::floweval
