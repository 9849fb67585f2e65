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

// vision::attenuate's image of one frame and prediction, made on first use.
class ExactMask {
 public:
  ExactMask(const std::uint8_t* frame, const std::uint8_t* background, int width, int height,
            const float* pred32, float threshold, std::vector<std::uint8_t>& scratch)
      : frame_(frame),
        background_(background),
        pred_(pred32),
        width_(width),
        height_(height),
        threshold_(threshold),
        out_(scratch) {}
  // The mask at pixel p (y * width + x), which must differ between frame and background.
  bool at(std::uint32_t p);
  bool used() const { return made_; }

 private:
  const std::uint8_t *frame_, *background_;
  const float* pred_;
  int width_, height_;
  float threshold_;
  std::vector<std::uint8_t>& out_;
  bool made_ = false;
};

class SparseMask {
 public:
  SparseMask(int width, int height, float threshold);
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
