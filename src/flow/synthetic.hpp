#pragma once
// A smooth synthetic texture with a known motion, for the flow tests and `bench flow`:
// frames of it shifted by a sub-pixel amount have an exactly known flow everywhere the
// texture is visible in both.
#include <cstdint>
#include <vector>

namespace efference::flow {

// (h, w) uint8 frame of a sum of oriented sinusoids (wavelengths 6 to 20 pixels at
// scale 1) sampled at (x - dx, y - dy): a frame shifted by (dx, dy) from the one at (0, 0),
// so the flow from the (0, 0) frame to it is (dx, dy). scale stretches the pattern (a
// larger image at the same field of view uses a proportionally larger scale).
std::vector<std::uint8_t> shifted_texture(int w, int h, double dx, double dy, double scale = 1.0);

}  // namespace efference::flow
