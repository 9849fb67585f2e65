#pragma once
// The output contract of `efference stats`: one JSON object per test (numbers with 17
// significant digits, non-finite values as the strings "NaN", "Infinity", "-Infinity"), or
// a short text report for people. Written here rather than with nlohmann-json, which the
// bench commands use: its dump() prints the shortest round-trip form (0.1), not the 17
// significant digits (0.10000000000000001) that this contract shares with the WRS2 reference
// files (tests/data/stats-oracle).
#include <string>

#include "stats/stats.hpp"

namespace efference::stats {

std::string json_number(double v);  // %.17g, or the quoted non-finite name
std::string json_string(const std::string& s);

std::string to_json(const T1wayResult& r);
std::string to_json(const LinconResult& r);
std::string to_json(const YuenResult& r);
std::string to_text(const T1wayResult& r);
std::string to_text(const LinconResult& r);
std::string to_text(const YuenResult& r);

}  // namespace efference::stats
