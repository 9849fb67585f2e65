#include "config/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"

namespace efference::config {

struct Config::Shared {
  toml::table table;
  std::string source_name;
  std::set<std::string> used;
  std::map<std::string, std::string> override_origin;  // key -> "--set key=value"
};

namespace {

std::string describe(const toml::node& n) {
  std::ostringstream ss;
  if (n.is_string())
    ss << '"' << *n.value<std::string>() << '"';
  else if (n.is_table())
    ss << "a table";
  else if (n.is_array())
    ss << "an array";
  else
    n.visit([&](auto&& v) { ss << v; });
  return ss.str();
}

std::string region(const toml::source_region& r, const std::string& fallback) {
  if (r.path && r.path->rfind("--set", 0) == 0) return *r.path;
  std::string file = r.path ? *r.path : fallback;  // not const: returned by move
  if (r.begin.line == 0) return file;
  return file + ":" + std::to_string(r.begin.line);
}

void apply_override(toml::table& root, const std::string& kv,
                    std::map<std::string, std::string>& origins) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0) throw ConfigError("--set " + kv + ": expected key=value");
  const std::string key = kv.substr(0, eq);
  const std::string value = kv.substr(eq + 1);
  const std::string origin = "--set " + kv;
  origins[key] = origin;
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value, origin);
    // "3\nfoo = 4" parses as v = 3 and a second key: the value was not one literal.
    if (parsed.size() != 1) throw toml::parse_error("not one value", toml::source_region{});
  } catch (const toml::parse_error&) {
    // Not a TOML literal: take it as a bare string (so --set scenario=DS2 works).
    parsed = toml::table{};
    parsed.insert("v", value);
  }
  toml::table* t = &root;
  std::string_view rest = key;
  while (true) {
    const auto dot = rest.find('.');
    const std::string part(rest.substr(0, dot));
    if (part.empty()) throw ConfigError(origin + ": empty component in key '" + key + "'");
    if (dot == std::string_view::npos) {
      t->insert_or_assign(part, *parsed.get("v"));
      break;
    }
    toml::node* child = t->get(part);
    if (!child) {
      t->insert(part, toml::table{});
      child = t->get(part);
    }
    if (!child->is_table())
      throw ConfigError(origin + ": '" + part + "' in key '" + key + "' is not a table");
    t = child->as_table();
    rest = rest.substr(dot + 1);
  }
}

}  // namespace

Config::Config(std::shared_ptr<Shared> shared, const toml::table* root, std::string prefix)
    : shared_(std::move(shared)), root_(root), prefix_(std::move(prefix)) {}
Config::~Config() = default;
Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;
Config::Config(const Config&) = default;

Config Config::parse(std::string_view text, const std::string& source_name,
                     const std::vector<std::string>& overrides) {
  auto shared = std::make_shared<Shared>();
  shared->source_name = source_name;
  try {
    shared->table = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    std::ostringstream ss;
    ss << source_name << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": TOML syntax error: " << e.description();
    throw ConfigError(ss.str());
  }
  for (const auto& kv : overrides) apply_override(shared->table, kv, shared->override_origin);
  const toml::table* root = &shared->table;
  return Config(std::move(shared), root, "");
}

Config Config::load(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError(path.string() + " is a directory, expected a TOML file");
  if (!std::filesystem::is_regular_file(path, ec))
    throw ConfigError(path.string() + ": no such file");
  return parse(read_file(path), path.string(), overrides);
}

std::string Config::full_key(std::string_view key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
}

void Config::mark(std::string_view key) const {
  // Marking a.b.c also marks a and a.b, so tables that hold known keys are not "unknown".
  const std::string k = full_key(key);
  for (std::size_t i = 0; i <= k.size(); ++i)
    if (i == k.size() || k[i] == '.') shared_->used.insert(k.substr(0, i));
}

const toml::node* Config::find(std::string_view key) const {
  const toml::node* n = root_;
  std::string_view rest = key;
  std::size_t done = 0;  // characters of key walked so far
  while (n && !rest.empty()) {
    const auto dot = rest.find('.');
    const auto part = rest.substr(0, dot);
    const toml::table* t = n->as_table();
    if (!t) {
      // A scalar where a table belongs (flow = 1, a top-level camera = 5): every key under
      // it would silently take its default.
      const std::string table(key.substr(0, done - 1));
      fail(table, "expected a table (holding '" + std::string(rest) + "'), got " + describe(*n));
    }
    n = t->get(part);
    done += part.size() + 1;
    rest = dot == std::string_view::npos ? std::string_view{} : rest.substr(dot + 1);
  }
  return n;
}

std::string Config::where(std::string_view key) const {
  if (auto it = shared_->override_origin.find(full_key(key)); it != shared_->override_origin.end())
    return it->second;
  const toml::node* n = find(key);
  return region(n ? n->source() : toml::source_region{}, shared_->source_name);
}

void Config::fail(std::string_view key, const std::string& what) const {
  throw ConfigError(where(key) + ": key '" + full_key(key) + "': " + what);
}

bool Config::has(std::string_view key) const {
  mark(key);
  return find(key) != nullptr;
}

double Config::get_double(std::string_view key, double def, double lo, double hi) const {
  mark(key);
  const toml::node* n = find(key);
  if (!n) return def;
  std::optional<double> v;
  if (n->is_floating_point()) v = n->value<double>();
  if (n->is_integer()) v = static_cast<double>(*n->value<std::int64_t>());
  if (!v) fail(key, "expected a number, got " + describe(*n));
  if (!std::isfinite(*v) || *v < lo || *v > hi) {
    std::ostringstream ss;
    ss << "expected a number in [" << lo << ", " << hi << "], got " << *v;
    fail(key, ss.str());
  }
  return *v;
}

std::int64_t Config::get_int(std::string_view key, std::int64_t def, std::int64_t lo,
                             std::int64_t hi) const {
  mark(key);
  const toml::node* n = find(key);
  if (!n) return def;
  if (!n->is_integer()) fail(key, "expected an integer, got " + describe(*n));
  const auto v = *n->value<std::int64_t>();
  if (v < lo || v > hi)
    fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                  "], got " + std::to_string(v));
  return v;
}

bool Config::get_bool(std::string_view key, bool def) const {
  mark(key);
  const toml::node* n = find(key);
  if (!n) return def;
  if (!n->is_boolean()) fail(key, "expected true or false, got " + describe(*n));
  return *n->value<bool>();
}

static std::string join_allowed(std::initializer_list<std::string_view> allowed) {
  std::string s;
  for (auto a : allowed) s += (s.empty() ? "" : ", ") + std::string("\"") + std::string(a) + "\"";
  return s;
}

std::string Config::get_string(std::string_view key, std::string_view def,
                               std::initializer_list<std::string_view> allowed) const {
  mark(key);
  const toml::node* n = find(key);
  if (!n) return std::string(def);
  if (!n->is_string()) fail(key, "expected a string, got " + describe(*n));
  std::string v = *n->value<std::string>();
  if (allowed.size() > 0) {
    bool ok = false;
    for (auto a : allowed) ok = ok || a == v;
    if (!ok) fail(key, "expected one of " + join_allowed(allowed) + ", got \"" + v + "\"");
  }
  return v;
}

std::string Config::require_string(std::string_view key,
                                   std::initializer_list<std::string_view> allowed) const {
  if (!find(key)) {
    mark(key);
    throw ConfigError(shared_->source_name + ": missing required key '" + full_key(key) + "'" +
                      (allowed.size() ? " (one of " + join_allowed(allowed) + ")" : ""));
  }
  return get_string(key, "", allowed);
}

std::vector<double> Config::get_doubles(std::string_view key, const std::vector<double>& def,
                                        std::size_t expected_size) const {
  mark(key);
  const toml::node* n = find(key);
  if (!n) return def;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of numbers, got " + describe(*n));
  std::vector<double> out;
  for (const auto& e : *a) {
    if (e.is_floating_point())
      out.push_back(*e.value<double>());
    else if (e.is_integer())
      out.push_back(static_cast<double>(*e.value<std::int64_t>()));
    else
      fail(key, "expected an array of numbers, found element " + describe(e));
  }
  if (expected_size && out.size() != expected_size)
    fail(key, "expected " + std::to_string(expected_size) + " numbers, got " +
                  std::to_string(out.size()));
  return out;
}

std::vector<std::string> Config::get_strings(std::string_view key,
                                             const std::vector<std::string>& def) const {
  mark(key);
  const toml::node* n = find(key);
  if (!n) return def;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of strings, got " + describe(*n));
  std::vector<std::string> out;
  for (const auto& e : *a) {
    if (!e.is_string()) fail(key, "expected an array of strings, found element " + describe(e));
    out.push_back(*e.value<std::string>());
  }
  return out;
}

Config Config::table(std::string_view key) const {
  mark(key);
  const toml::node* n = find(key);
  if (!n) {
    static const toml::table empty;
    return Config(shared_, &empty, full_key(key));
  }
  if (!n->is_table()) fail(key, "expected a table, got " + describe(*n));
  return Config(shared_, n->as_table(), full_key(key));
}

std::vector<Config> Config::table_array(std::string_view key) const {
  mark(key);
  const toml::node* n = find(key);
  std::vector<Config> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables())
    fail(key, "expected an array of tables ([[" + full_key(key) + "]])");
  for (std::size_t i = 0; i < a->size(); ++i)
    out.push_back(
        Config(shared_, (*a)[i].as_table(), full_key(key) + "[" + std::to_string(i) + "]"));
  return out;
}

std::vector<std::string> Config::keys(std::string_view key) const {
  const toml::node* n = key.empty() ? root_ : find(key);
  std::vector<std::string> out;
  if (n && n->is_table())
    for (const auto& [k, v] : *n->as_table()) out.emplace_back(k.str());
  return out;
}

std::vector<std::string> Config::keys_in_file_order(std::string_view key) const {
  const toml::node* n = key.empty() ? root_ : find(key);
  std::vector<std::pair<std::pair<std::uint32_t, std::uint32_t>, std::string>> at;
  constexpr std::uint32_t kNoLine = 0xffffffffu;  // an override's key: after the file's
  if (n && n->is_table())
    for (const auto& [k, v] : *n->as_table()) {
      const auto& b = v.source().begin;
      at.push_back({{b.line ? b.line : kNoLine, b.column}, std::string(k.str())});
    }
  std::sort(at.begin(), at.end());
  std::vector<std::string> out;
  out.reserve(at.size());
  for (auto& [pos, k] : at) out.push_back(std::move(k));
  return out;
}

std::string Config::where_key(std::string_view key) const {
  const toml::node* n = root_->get(key);
  return region(n ? n->source() : toml::source_region{}, shared_->source_name);
}

std::vector<std::string> Config::array_literals(std::string_view key) const {
  const toml::node* n = root_->get(key);
  const toml::array* a = n ? n->as_array() : nullptr;
  const std::string what = where_key(key) + ": key '" + full_key(key) + "': expected ";
  if (!a || a->empty() || a->is_array_of_tables())
    throw ConfigError(what + "a non-empty array of values, got " +
                      (n ? describe(*n) : std::string("nothing")));
  mark(key);
  std::vector<std::string> out;
  for (const toml::node& e : *a) {
    if (e.is_array() || e.is_table()) throw ConfigError(what + "values, got " + describe(e));
    std::ostringstream ss;
    e.visit([&](auto&& v) { ss << toml::toml_formatter(v, toml::format_flags::none); });
    out.push_back(ss.str());
  }
  return out;
}

Config Config::without(std::string_view key) const {
  auto shared = std::make_shared<Shared>();
  shared->source_name = shared_->source_name;
  shared->override_origin = shared_->override_origin;
  shared->table = shared_->table;
  shared->table.erase(key);
  const toml::table* root = &shared->table;
  return Config(std::move(shared), root, "");
}

namespace {
void collect_unknown(const toml::table& t, const std::string& prefix,
                     const std::set<std::string>& used, const std::string& source,
                     const std::map<std::string, std::string>& origins,
                     std::vector<std::string>& errors) {
  for (const auto& [k, v] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (!used.count(key)) {
      auto o = origins.find(key);
      errors.push_back((o != origins.end() ? o->second : region(v.source(), source)) +
                       ": unknown key '" + key + "'");
      continue;
    }
    if (const auto* sub = v.as_table()) collect_unknown(*sub, key, used, source, origins, errors);
    if (const auto* arr = v.as_array(); arr && arr->is_array_of_tables())
      for (std::size_t i = 0; i < arr->size(); ++i)
        collect_unknown(*(*arr)[i].as_table(), key + "[" + std::to_string(i) + "]", used, source,
                        origins, errors);
  }
}
}  // namespace

void Config::finish() const {
  std::vector<std::string> errors;
  collect_unknown(*root_, prefix_, shared_->used, shared_->source_name, shared_->override_origin,
                  errors);
  if (errors.empty()) return;
  std::string msg = errors.front();
  for (std::size_t i = 1; i < errors.size(); ++i) msg += "\n" + errors[i];
  throw ConfigError(msg);
}

std::string Config::canonical() const {
  std::ostringstream ss;
  ss << toml::toml_formatter(*root_, toml::format_flags::none);
  return ss.str();
}

std::string Config::hash_hex() const { return fnv1a_hex(canonical()); }

const std::string& Config::source_name() const { return shared_->source_name; }

}  // namespace efference::config
