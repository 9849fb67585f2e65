#pragma once
// Text helpers of the CSV and TOML-like readers.
#include <string_view>

namespace efference {

// `s` without leading blanks and trailing blanks or a carriage return (CRLF files).
inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

}  // namespace efference
