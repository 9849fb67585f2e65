#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <cassert>
#include <stdexcept>
#include <string>

#include "render/renderer.hpp"

namespace efference::render {

std::vector<std::uint8_t> tag36h11_image(int tag_id) {
  apriltag_family_t* fam = tag36h11_create();
  if (tag_id < 0 || static_cast<std::uint32_t>(tag_id) >= fam->ncodes) {
    const auto n = fam->ncodes;
    tag36h11_destroy(fam);
    throw std::invalid_argument("tag36h11_image: tag id " + std::to_string(tag_id) +
                                " outside [0, " + std::to_string(n) + ")");
  }
  // The layout of libapriltag's apriltag_to_image(), rebuilt from the family tables (that
  // function's result can only be freed with image_u8_destroy, which the Debian library does
  // not export): a one-cell white ring, a black border, and the code's bits, most
  // significant first, at (bit_x, bit_y) inside the border.
  assert(fam->total_width == kTagCells && !fam->reversed_border);
  const int n = fam->total_width;
  const int border_start = (n - fam->width_at_border) / 2;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(n) * n, 0);
  for (int i = 0; i < n; ++i) {
    out[i] = out[(n - 1) * n + i] = out[i * n] = out[i * n + n - 1] = 255;
  }
  const std::uint64_t code = fam->codes[tag_id];
  for (std::uint32_t i = 0; i < fam->nbits; ++i)
    if (code & (std::uint64_t{1} << (fam->nbits - i - 1)))
      out[(fam->bit_y[i] + border_start) * n + fam->bit_x[i] + border_start] = 255;
  tag36h11_destroy(fam);
  return out;
}

}  // namespace efference::render
