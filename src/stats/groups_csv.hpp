#pragma once
// The `group,value` CSV that `efference stats` reads: one observation per row, groups in
// order of first appearance.
#include <filesystem>
#include <string_view>
#include <vector>

#include "stats/stats.hpp"

namespace efference::stats {

// Throws InputError naming the file, the line and what was wrong (bad header, wrong field
// count, empty group label, non-numeric or non-finite value, no data).
std::vector<Sample> parse_groups_csv(std::string_view text, const std::string& name);
std::vector<Sample> read_groups_csv(const std::filesystem::path& path);

}  // namespace efference::stats
