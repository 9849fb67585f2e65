#pragma once
// The attenuation mask at a few pixels, bit for bit vision::attenuate's.
//
// vision::attenuate resizes the 32x32 prediction to the whole detection image and
// binarises it (> threshold). The board-crop path needs the mask only where the frame
// differs from the background inside a board's crop (elsewhere pasting the background
// changes nothing), so SparseMask samples the same bilinear resize at those pixels only.
// The compiler may contract this file's and vision's arithmetic into FMAs differently, so
// the two values may differ in their last bits. Where a value lies within a bound of that
// difference from the threshold, the bit is read from vision::attenuate's own image of the
// frame instead (made once per frame and prediction, on first need): every bit is vision's.
#include <cstdint>
#include <span>
#include <vector>

namespace efference::attenuate {

// vision::attenuate's mask of one frame and prediction, a row at a time on first use: the
// row's resized values from vision::resize_bilinear_rows, which vision::attenuate uses too.
class ExactMask {
 public:
  struct Scratch {                   // one thread's buffers, reused from frame to frame
    std::vector<float> up;           // (height, width), the rows made
    std::vector<std::uint8_t> made;  // (height)
  };
  ExactMask(const float* pred32, int width, int height, float threshold, Scratch& scratch)
      : pred_(pred32), width_(width), height_(height), threshold_(threshold), s_(scratch) {}
  // The mask at pixel p (y * width + x): whether vision::attenuate pastes the background there.
  bool at(std::uint32_t p);
  bool used() const { return used_; }

 private:
  const float* pred_;
  int width_, height_;
  float threshold_;
  Scratch& s_;
  bool used_ = false;
};

class SparseMask {
 public:
  // What the mask covers of a rectangle, read from the extremes of the prediction cells its
  // resize uses there: nothing, everything, or some of it (then evaluate() says which).
  enum class Cover { None, All, Some };

  SparseMask(int width, int height, float threshold);
  // Over columns [x0, x0 + w) and rows [y0, y0 + h) of the detection image. None and All
  // hold for every pixel's bit as evaluate() would give it, with the same bound on rounding.
  Cover cover(const float* pred32, int x0, int y0, int w, int h) const;
  // The mask of `pred32` at `pixels` (indices y * width + x, each differing between frame
  // and background): bit j of `bits` (64 per word, the tail zero) for pixels[j]. Returns
  // whether any bit is set.
  bool evaluate(const float* pred32, std::span<const std::uint32_t> pixels, ExactMask& exact,
                std::vector<std::uint64_t>& bits) const;

 private:
  struct Tap {
    int i0, i1;  // input cells (columns or rows of the 32x32 prediction)
    float w;     // weight of i1
  };
  int width_;
  float threshold_;
  std::vector<Tap> tx_, ty_;
};

}  // namespace efference::attenuate
