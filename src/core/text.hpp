#pragma once
// Text helpers of the CSV and TOML-like readers.
#include <cstddef>
#include <string_view>

namespace efference {

// `s` without leading blanks and trailing blanks or a carriage return (CRLF files).
inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// f(line_no, line) for every line of `text` that is not blank, trimmed, numbered from 1 as in
// the file, so that a reader's error can name the line.
template <class F>
void for_each_line(std::string_view text, F&& f) {
  std::size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (!line.empty()) f(line_no, line);
  }
}

}  // namespace efference
