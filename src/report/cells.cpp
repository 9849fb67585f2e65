// Escaping for the tables' cells.
#include "report/cells.hpp"

#include <cstdio>

namespace efference::report {

std::string shortg(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string md_cell(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|' || c == '*' || c == '_' || c == '<' || c == '>') o += '\\';
    o += c;
  }
  return o;
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}

std::string tex_cell(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '\\':
        o += "\\textbackslash{}";
        break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        o += '\\';
        o += c;
        break;
      case '~':
        o += "\\textasciitilde{}";
        break;
      case '^':
        o += "\\textasciicircum{}";
        break;
      case '<':
        o += "$<$";
        break;
      case '>':
        o += "$>$";
        break;
      default:
        o += c;
    }
  }
  return o;
}

}  // namespace efference::report
