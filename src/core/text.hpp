#pragma once
// Text helpers of the CSV and TOML-like readers.
#include <cstddef>
#include <cstdio>
#include <string>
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

// `s` as a message can show it: bytes outside printable ASCII as \xHH, and a leading UTF-8
// byte order mark named ("<UTF-8 BOM>"), which a terminal would print as nothing.
inline std::string visible(std::string_view s) {
  std::string out;
  if (s.substr(0, 3) == "\xEF\xBB\xBF") {
    out = "<UTF-8 BOM>";
    s.remove_prefix(3);
  }
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out.push_back(c);
    } else {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02X", u);
      out += hex;
    }
  }
  return out;
}

// For a header that did not match: what to do about a byte order mark, if there is one.
inline std::string bom_hint(std::string_view line) {
  return line.substr(0, 3) == "\xEF\xBB\xBF"
             ? " (the file starts with a UTF-8 byte order mark, bytes EF BB BF: save it "
               "without one)"
             : "";
}

}  // namespace efference
