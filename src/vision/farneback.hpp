#pragma once
// Dense optical-flow magnitude, the network's target: OpenCV Farneback on the 32x32 uint8
// frames with the reference's parameters, magnitude divided by a scale (52 in the
// reference) and not clipped.
#include <cstdint>

namespace efference::vision {

struct FarnebackParams {
  double pyr_scale = 0.5;
  int levels = 3;
  int winsize = 5;
  int iterations = 3;
  int poly_n = 5;
  double poly_sigma = 0.9;
  int flags = 0;
};

// prev, next (h,w) uint8 row-major -> out (h,w) = |flow(prev -> next)| / scale.
// Thread-safe (no shared state); call pin_opencv_threads() once so OpenCV does not start
// its own pool inside our OpenMP threads.
void farneback_magnitude(const std::uint8_t* prev, const std::uint8_t* next, int w, int h,
                         const FarnebackParams& params, float scale, float* out);

// The flow field itself: u, v (h,w) in pixels, x right and y down. farneback_magnitude's output
// is sqrt(u^2 + v^2) * (1 / scale) of these, in float.
void farneback_flow(const std::uint8_t* prev, const std::uint8_t* next, int w, int h,
                    const FarnebackParams& params, float* u, float* v);

// cv::setNumThreads(1), OpenCL off, and records OpenCV's version for provenance.
void pin_opencv_threads();

}  // namespace efference::vision
