#pragma once
// What attenuation edits and the detector reads: the test part's frames t+1 at the detection
// resolution (/samples/image_hi) and the stored background (/background/image_hi), and the
// frames' episodes (/samples/episode), which make the test sequences a ramp runs over.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace efference::attenuate {

struct DetectionImages {
  int width = 0, height = 0;
  std::int64_t count = 0;
  std::vector<std::uint8_t> frames;      // (count, height, width)
  std::vector<std::uint8_t> background;  // (height, width)
  std::vector<std::int32_t> episode;     // (count) each frame's episode index
  const std::uint8_t* frame(std::int64_t i) const {
    return frames.data() + static_cast<std::size_t>(i) * width * height;
  }
};

// The test part, the same samples as the trainer's test set (data::part_range). Throws
// InputError naming the file if the schema or shapes are not as expected.
DetectionImages load_detection_images(const std::filesystem::path& dataset);

}  // namespace efference::attenuate
