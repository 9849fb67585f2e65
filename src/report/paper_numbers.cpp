// analysis/paper.toml: the paper's numbers as printed, read through the config module so that
// an unknown or malformed key is an error naming the file, line and key.
#include "report/paper_numbers.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "config/config.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "report/report.hpp"

namespace efference::report {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }

bool is_mark(const std::string& m) {
  // Table V prints "n.s" where Tables III and IV print "n.s.".
  return m == "n.s." || m == "n.s" || m == "*" || m == "**" || m == "***";
}

std::optional<Printed> printed(const config::Config& c, const std::string& key, bool p_value) {
  if (!c.has(key)) return std::nullopt;
  const std::string where = c.where(key) + ": key '" + key + "'";
  Printed v;
  try {
    v = parse_printed(c.get_string(key, ""), where);
  } catch (const InputError& e) {
    throw ConfigError(e.what());
  }
  if (v.below && !p_value) throw ConfigError(where + ": only a p is printed as '< x'");
  if (p_value && (v.value < 0 || v.value > 1))
    throw ConfigError(where + ": a p must be in [0, 1], got " + v.text);
  if (!p_value && key != "M" && v.value < 0)
    throw ConfigError(where + ": " + key + " cannot be negative, got " + v.text);
  return v;
}

std::optional<bool> claim(const config::Config& c, const std::string& key) {
  if (!c.has(key)) return std::nullopt;
  return c.get_bool(key, false);
}

// The group names analyse gives a test's groups (its TestBlock::groups labels).
std::vector<std::string> group_names(const std::string& what, const std::string& experiment) {
  if (what == "markers") return metrics::attenuated_conditions();
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t c = experiment.find(',', start);
    out.push_back(val_loss_group(experiment.substr(start, c - start)));
    if (c == std::string::npos) return out;
    start = c + 1;
  }
}

void require_group(const config::Config& c, const std::string& key, const std::string& name,
                   const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (n == name) return;
  std::string all;
  for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
  throw ConfigError(c.where(key) + ": key '" + key + "': '" + name +
                    "' is not a group of this test (" + all + ")");
}

PaperTest read_test(const config::Config& t) {
  PaperTest x;
  x.where = t.require_string("where");
  x.what = t.require_string("what", {"markers", "val_loss"});
  x.experiment = t.require_string("experiment");
  x.phase = static_cast<int>(t.get_int("phase", 0, 0, 1000));
  x.F = printed(t, "F", false);
  x.df1 = printed(t, "df1", false);
  x.df2 = printed(t, "df2", false);
  x.p = printed(t, "p", true);
  x.significant = claim(t, "significant");
  if (x.p && !(x.F && x.df1 && x.df2))
    throw ConfigError(t.where("p") + ": a test's p needs its F, df1 and df2");
  const std::vector<std::string> names = group_names(x.what, x.experiment);
  for (const config::Config& g : t.table_array("group")) {
    PaperGroup y;
    y.where = g.require_string("where");
    y.name = g.require_string("name");
    require_group(g, "name", y.name, names);
    for (const auto& other : x.groups)
      if (other.name == y.name)
        throw ConfigError(g.where("name") + ": group '" + y.name + "' is given twice");
    y.M = printed(g, "M", false);
    y.SD = printed(g, "SD", false);
    x.groups.push_back(std::move(y));
  }
  for (const config::Config& q : t.table_array("pair")) {
    PaperPair y;
    y.where = q.require_string("where");
    y.a = q.require_string("a");
    y.b = q.require_string("b");
    require_group(q, "a", y.a, names);
    require_group(q, "b", y.b, names);
    if (y.a == y.b) throw ConfigError(q.where("b") + ": a pair needs two different groups");
    y.p = printed(q, "p", true);
    y.mark = q.get_string("mark", "");
    if (!y.mark.empty() && !is_mark(y.mark))
      throw ConfigError(q.where("mark") + ": key 'mark': expected n.s., *, ** or ***, got '" +
                        y.mark + "'");
    y.significant = claim(q, "significant");
    if (int(y.p.has_value()) + int(!y.mark.empty()) + int(y.significant.has_value()) != 1)
      throw ConfigError(q.where("a") +
                        ": a pair states exactly one of p, mark and significant (one place "
                        "in the paper per entry)");
    y.larger = q.get_string("larger", "");
    if (!y.larger.empty() && y.larger != y.a && y.larger != y.b)
      throw ConfigError(q.where("larger") + ": key 'larger' must name a or b, got '" + y.larger +
                        "'");
    y.implied = q.get_string("implied", "");
    if (!y.implied.empty() && y.implied != y.a && y.implied != y.b)
      throw ConfigError(q.where("implied") + ": key 'implied' must name a or b, got '" + y.implied +
                        "'");
    if (!y.implied.empty() && !y.larger.empty())
      throw ConfigError(q.where("implied") +
                        ": a pair states 'larger' or implies it ('implied'), not both");
    x.pairs.push_back(std::move(y));
  }
  return x;
}

}  // namespace

Printed parse_printed(const std::string& text, const std::string& where) {
  Printed v;
  v.text = text;
  std::string_view s = trim(text);
  if (!s.empty() && s.front() == '<') {
    v.below = true;
    s = trim(s.substr(1));
  }
  // [-]digits[.digits][e[+-]digits], nothing else: the printed form decides the rounding.
  std::size_t i = 0;
  if (i < s.size() && s[i] == '-') ++i;
  const std::size_t int_start = i;
  while (i < s.size() && is_digit(s[i])) ++i;
  bool ok = i > int_start;
  if (ok && i < s.size() && s[i] == '.') {
    const std::size_t frac = ++i;
    while (i < s.size() && is_digit(s[i])) ++i;
    v.decimals = static_cast<int>(i - frac);
    ok = v.decimals > 0;
  }
  int exponent = 0;
  if (ok && i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    v.scientific = true;
    const std::size_t e = ++i;
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    const std::size_t digits = i;
    while (i < s.size() && is_digit(s[i])) ++i;
    ok = i > digits;
    if (ok) exponent = std::atoi(std::string(s.substr(e, i - e)).c_str());
  }
  if (!ok || i != s.size())
    throw InputError(where + ": '" + text +
                     "' is not a number as printed (e.g. 245.343, 4.69e-05, < 0.0001)");
  v.value = std::strtod(std::string(s).c_str(), nullptr);
  v.half_unit = 0.5 * std::pow(10.0, exponent - v.decimals);
  return v;
}

std::string format_like(double v, const Printed& like) {
  char b[64];
  std::snprintf(b, sizeof b, like.scientific ? "%.*e" : "%.*f", like.decimals, v);
  return b;
}

bool pair_significant(const PaperPair& s, double alpha) {
  if (s.p) return s.p->below ? s.p->value <= alpha : s.p->value < alpha;
  if (!s.mark.empty()) return s.mark != "n.s." && s.mark != "n.s";
  return s.significant.value_or(false);
}

std::optional<bool> test_significant(const PaperTest& t, double alpha) {
  if (t.p) return t.p->below ? t.p->value <= alpha : t.p->value < alpha;
  return t.significant;
}

PaperNumbers parse_paper_numbers(std::string_view text, const std::string& name) {
  const config::Config c = config::Config::parse(text, name);
  PaperNumbers n;
  n.source = name;
  n.hash = c.hash_hex();
  n.alpha = c.get_double("alpha", 0.05, 1e-6, 0.5);
  for (const config::Config& t : c.table_array("test")) n.tests.push_back(read_test(t));
  c.finish();
  if (n.tests.empty()) throw ConfigError(name + ": no [[test]] entries");
  return n;
}

PaperNumbers read_paper_numbers(const std::filesystem::path& path) {
  return parse_paper_numbers(read_file(path), path.string());
}

}  // namespace efference::report
