// `efference bench flow`: frames per second of the two optical-flow estimators on one
// thread, at the network's 32x32 and at the 320x240 detection resolution: OpenCV Farneback
// with the dataset's parameters (datasets/SCHEMA.md) and the variational (Horn-Schunck on
// CHOLMOD) estimator. The frames are a synthetic texture and the same texture shifted by a
// known amount, scaled with the image so both sizes see the same motion of the same scene.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "flow/synthetic.hpp"
#include "flow/variational_flow.hpp"
#include "vision/flow.hpp"

namespace efference::cli {
namespace {

// The motion at 32x32, in pixels; larger images see it scaled by width / 32.
constexpr double kShiftX = 0.6, kShiftY = -0.4;

struct Result {
  int width, height;
  const char* estimator;
  long long frames;
  double seconds;
  double first_frame_s;    // includes the variational solver's one-off ordering per size
  double magnitude_error;  // mean |estimated - true| magnitude off the border, pixels
};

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
Result time_estimator(int w, int h, const char* name, double min_s, double truth, F once) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const std::vector<float> mag = once();
  Result r{w,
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

int run(const Args& args) {
  ArgParser p("efference bench flow [--seconds S] [--format json]",
              "Times Farneback (the dataset's parameters) and the variational estimator on one\n"
              "thread at 32x32 and 320x240, on a synthetic texture shifted by (0.6, -0.4) px at\n"
              "32x32 (scaled with the image). frames_per_s excludes each estimator's first\n"
              "frame (reported apart: the variational solver orders each level's system\n"
              "once per size); magnitude_error is the mean |estimated - true| flow magnitude\n"
              "in pixels away from the border.");
  p.option("seconds", "S", "minimum timed seconds per estimator and size", "2");
  p.option("format", "FMT", "text or json", "text");
  if (!p.parse(args)) return 0;
  const double min_s = p.get_double("seconds");
  if (!(min_s >= 0) || min_s > 3600) throw UsageError("--seconds: expected 0..3600");
  const std::string format = p.get("format");
  if (format != "text" && format != "json")
    throw UsageError("--format: expected text or json, got '" + format + "'");
  vision::pin_opencv_threads();

  std::vector<Result> results;
  for (const auto& size : {std::pair{32, 32}, std::pair{320, 240}}) {
    // Plain locals, not a structured binding: the lambdas below capture them, and clang 14
    // (so clang-tidy) does not yet implement C++20's capture of structured bindings.
    const int w = size.first, h = size.second;
    const double scale = w / 32.0, dx = kShiftX * scale, dy = kShiftY * scale;
    const double truth = std::hypot(dx, dy);
    const auto a = flow::shifted_texture(w, h, 0, 0, scale);
    const auto b = flow::shifted_texture(w, h, dx, dy, scale);
    std::vector<float> mag(static_cast<std::size_t>(w) * h);
    results.push_back(time_estimator(w, h, "farneback", min_s, truth, [&] {
      vision::flow_magnitude(a.data(), b.data(), w, h, vision::FarnebackParams{}, 1.0f, mag.data());
      return mag;
    }));
    flow::VariationalFlow vf;
    results.push_back(time_estimator(w, h, "variational", min_s, truth, [&] {
      return flow::magnitude(vf.estimate(a.data(), b.data(), w, h));
    }));
  }

  if (format == "json") {
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (const Result& r : results)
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
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("bench flow: 1 thread, texture shifted by (%.1f, %.1f) px at 32x32\n", kShiftX,
                kShiftY);
    std::printf("  %-8s %-12s %12s %12s %14s %16s\n", "size", "estimator", "frames/s", "ms/frame",
                "first frame ms", "|mag err| px");
    for (const Result& r : results) {
      const std::string size = std::to_string(r.width) + "x" + std::to_string(r.height);
      std::printf("  %-8s %-12s %12.2f %12.3f %14.3f %16.4f\n", size.c_str(), r.estimator,
                  r.frames / r.seconds, 1e3 * r.seconds / r.frames, 1e3 * r.first_frame_s,
                  r.magnitude_error);
    }
  }
  return 0;
}

Registrar reg{{"bench flow", "time Farneback and the variational flow (frames/s)", run}};

}  // namespace
}  // namespace efference::cli
