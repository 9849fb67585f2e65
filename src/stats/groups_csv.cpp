#include "stats/groups_csv.hpp"

#include <cmath>
#include <cstdlib>
#include <map>
#include <string>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/text.hpp"

namespace efference::stats {
namespace {

std::string_view unquote(std::string_view s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') return s.substr(1, s.size() - 2);
  return s;
}

}  // namespace

std::vector<Sample> parse_groups_csv(std::string_view text, const std::string& name) {
  std::vector<Sample> groups;
  std::map<std::string, std::size_t> index;
  bool header = false;
  for_each_line(text, [&](std::size_t line_no, std::string_view line) {
    auto fail = [&](const std::string& what) {
      throw InputError(name + ":" + std::to_string(line_no) + ": " + what);
    };
    const std::size_t comma = line.find(',');
    if (comma == std::string_view::npos || line.find(',', comma + 1) != std::string_view::npos)
      fail("expected 2 comma-separated fields (group,value), got '" + visible(line) + "'" +
           (header ? "" : bom_hint(line)));
    const std::string_view f1 = unquote(trim(line.substr(0, comma)));
    const std::string_view f2 = unquote(trim(line.substr(comma + 1)));
    if (!header) {
      if (f1 != "group" || f2 != "value")
        fail("expected the header 'group,value', got '" + visible(line) + "'" + bom_hint(line));
      header = true;
      return;
    }
    if (f1.empty()) fail("empty group label");
    const std::string num(f2);
    char* stop = nullptr;
    const double v = std::strtod(num.c_str(), &stop);
    // strtod also reads hexadecimal ("0x10" is 16) and "inf"/"nan": a CSV value is decimal.
    if (num.empty() || stop != num.c_str() + num.size() ||
        num.find_first_of("xXpP") != std::string::npos)
      fail("value '" + num + "' of group '" + std::string(f1) + "' is not a number");
    if (!std::isfinite(v))
      fail("value '" + num + "' of group '" + std::string(f1) + "' is not a finite number");
    const std::string label(f1);
    auto it = index.find(label);
    if (it == index.end()) {
      it = index.emplace(label, groups.size()).first;
      groups.push_back({label, {}});
    }
    groups[it->second].values.push_back(v);
  });
  if (!header) throw InputError(name + ": empty file (expected the header 'group,value')");
  if (groups.empty()) throw InputError(name + ": no data rows after the header");
  return groups;
}

std::vector<Sample> read_groups_csv(const std::filesystem::path& path) {
  return parse_groups_csv(read_file(path), path.string());
}

}  // namespace efference::stats
