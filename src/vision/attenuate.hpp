#pragma once
// Sensory attenuation (the reference's step after prediction): the predicted 32x32 flow is
// resized bilinearly to the detection resolution and binarised (> threshold); pixels of
// frame t+1 under the mask are replaced by the stored background.
#include <cstdint>

namespace efference::vision {

// in (32,32) -> out (h,w), bilinear with half-pixel centres and edge clamping (the same
// sampling as cv::resize INTER_LINEAR when enlarging).
void resize_bilinear(const float* in, int in_w, int in_h, float* out, int w, int h);
// Rows [y_begin, y_end) of that output, into out (rows of w, the first at row y_begin). One
// compiled function computes every row for both, so each value is resize_bilinear's, bit for
// bit, and attenuate's.
void resize_bilinear_rows(const float* in, int in_w, int in_h, float* out, int w, int h,
                          int y_begin, int y_end);

// frame_hi, background_hi (h,w) uint8; predicted_flow32 (32,32) -> out (h,w):
// out = background where resize(predicted) > threshold, else frame. out may alias frame_hi.
void attenuate(const std::uint8_t* frame_hi, const std::uint8_t* background_hi, int w, int h,
               const float* predicted_flow32, float threshold, std::uint8_t* out);

}  // namespace efference::vision
