#include "attenuate/detection_images.hpp"

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/split.hpp"

namespace efference::attenuate {

DetectionImages load_detection_images(const std::filesystem::path& dataset) {
  const data::DatasetInfo info = data::read_info(dataset);
  const auto [begin, end] = [&] {
    try {
      return data::part_range(info, data::Part::Test);
    } catch (const InputError& e) {
      throw InputError(dataset.string() + ": " + e.what());
    }
  }();
  const data::Samples s = data::read_samples(dataset, begin, end - begin, true);
  const data::Background bg = data::read_background(dataset);
  DetectionImages d;
  d.width = info.hi_width;
  d.height = info.hi_height;
  d.count = s.count;
  const std::size_t px = static_cast<std::size_t>(d.width) * d.height;
  if (s.count != end - begin || s.image_hi.size() != px * static_cast<std::size_t>(s.count) ||
      bg.image_hi.size() != px)
    throw InputError(dataset.string() + ": /samples/image_hi or /background/image_hi is not " +
                     std::to_string(d.height) + "x" + std::to_string(d.width) + " per image");
  if (s.episode.size() != static_cast<std::size_t>(s.count))
    throw InputError(dataset.string() + ": /samples/episode has " +
                     std::to_string(s.episode.size()) + " rows in the test part, not " +
                     std::to_string(s.count));
  d.frames = s.image_hi;
  d.background = bg.image_hi;
  d.episode = s.episode;
  return d;
}

}  // namespace efference::attenuate
