#include "floweval/bench.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "flow/synthetic.hpp"
#include "flow/variational_flow.hpp"
#include "vision/farneback.hpp"

namespace efference::floweval {
namespace {

// Mean |m - truth| over pixels farther than a tenth of the width from the edge (where the
// texture enters or leaves the frame, the truth is not observable).
double magnitude_error(const std::vector<float>& mag, int w, int h, double truth) {
  const int b = std::max(2, w / 10);
  double sum = 0;
  long long n = 0;
  for (int y = b; y < h - b; ++y)
    for (int x = b; x < w - b; ++x) {
      sum += std::abs(mag[static_cast<std::size_t>(y) * w + x] - truth);
      ++n;
    }
  return sum / static_cast<double>(n);
}

// Runs `once` (which returns the magnitude field) until `min_s` seconds have passed, after
// one timed first call.
template <class F>
FlowBenchRow time_estimator(int w, int h, const char* name, double min_s, double truth, F once) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const auto& mag = once();  // a reference or a temporary kept alive
  FlowBenchRow r{w,
                 h,
                 name,
                 0,
                 0,
                 std::chrono::duration<double>(clock::now() - t0).count(),
                 magnitude_error(mag, w, h, truth)};
  const auto t1 = clock::now();
  do {
    once();
    ++r.frames;
    r.seconds = std::chrono::duration<double>(clock::now() - t1).count();
  } while (r.seconds < min_s);
  return r;
}

std::string line(const char* fmt, auto... args) {
  char b[256];
  std::snprintf(b, sizeof b, fmt, args...);
  return b;
}

}  // namespace

std::vector<FlowBenchRow> bench_flow(double min_s) {
  vision::pin_opencv_threads();
  std::vector<FlowBenchRow> results;
  for (const auto& size : {std::pair{32, 32}, std::pair{320, 240}}) {
    // Plain locals, not a structured binding: the lambdas below capture them, and clang 14
    // (so clang-tidy) does not yet implement C++20's capture of structured bindings.
    const int w = size.first, h = size.second;
    const double scale = w / 32.0, dx = kShiftX * scale, dy = kShiftY * scale;
    const double truth = std::hypot(dx, dy);
    const auto a = flow::shifted_texture(w, h, 0, 0, scale);
    const auto b = flow::shifted_texture(w, h, dx, dy, scale);
    std::vector<float> mag(static_cast<std::size_t>(w) * h);
    results.push_back(
        time_estimator(w, h, "farneback", min_s, truth, [&]() -> const std::vector<float>& {
          vision::farneback_magnitude(a.data(), b.data(), w, h, vision::FarnebackParams{}, 1.0f,
                                      mag.data());
          return mag;
        }));
    flow::VariationalFlow vf;
    results.push_back(time_estimator(w, h, "variational", min_s, truth, [&] {
      return flow::magnitude(vf.estimate(a.data(), b.data(), w, h));
    }));
  }
  return results;
}

std::string flow_bench_json(const std::vector<FlowBenchRow>& results) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const FlowBenchRow& r : results)
    rows.push_back({{"width", r.width},
                    {"height", r.height},
                    {"estimator", r.estimator},
                    {"frames", r.frames},
                    {"seconds", r.seconds},
                    {"frames_per_s", r.frames / r.seconds},
                    {"first_frame_s", r.first_frame_s},
                    {"magnitude_error", r.magnitude_error}});
  const nlohmann::ordered_json j = {
      {"bench", "flow"}, {"threads", 1}, {"shift_32x32", {kShiftX, kShiftY}}, {"results", rows}};
  return j.dump() + "\n";
}

std::string flow_bench_text(const std::vector<FlowBenchRow>& results) {
  std::string s;
  s +=
      line("bench flow: 1 thread, texture shifted by (%.1f, %.1f) px at 32x32\n", kShiftX, kShiftY);
  s += line("  %-8s %-12s %12s %12s %14s %16s\n", "size", "estimator", "frames/s", "ms/frame",
            "first frame ms", "|mag err| px");
  for (const FlowBenchRow& r : results) {
    const std::string size = std::to_string(r.width) + "x" + std::to_string(r.height);
    s += line("  %-8s %-12s %12.2f %12.3f %14.3f %16.4f\n", size.c_str(), r.estimator,
              r.frames / r.seconds, 1e3 * r.seconds / r.frames, 1e3 * r.first_frame_s,
              r.magnitude_error);
  }
  return s;
}

}  // namespace efference::floweval
