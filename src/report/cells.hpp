#pragma once
// A text put into a table cell of Markdown, CSV or LaTeX, escaped for it; and a number in
// the short form the tables' headers use. Shared by every table compare writes.
#include <string>

namespace efference::report {

std::string md_cell(const std::string& s);   // | * _ < > escaped
std::string csv_cell(const std::string& s);  // quoted when it holds , " or a newline
std::string tex_cell(const std::string& s);  // LaTeX's specials escaped, < > in math
std::string shortg(double v);                // printf %g

}  // namespace efference::report
