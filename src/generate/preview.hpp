#pragma once
// Contact sheets of dataset samples so a person can look at the scene: for each sample,
// the detection image (frame i+1), the 32x32 network image (frame i), the flow target as a
// heat map and the source mask in colours, side by side at the detection image's height.
#include <filesystem>
#include <string>
#include <vector>

namespace efference::generate {

// Writes DIR/sample_<index>.png for samples [first, first+count) of `dataset`; returns the
// paths. flow_max: flow value drawn at the top of the colour map (<= 0: the largest value
// in the shown samples).
std::vector<std::filesystem::path> write_preview(const std::filesystem::path& dataset,
                                                 const std::filesystem::path& dir,
                                                 std::int64_t first, std::int64_t count,
                                                 float flow_max = 0.0f);

}  // namespace efference::generate
