#pragma once
// A job or dataset file (TOML) with `--set key=value` overrides. Every getter validates
// type and range and marks its key as known; finish() rejects keys nobody asked for, so a
// typo in a job file is an error naming the file, line and key, never silently ignored.
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace efference::config {

class Config {
 public:
  // Reads `path`, applies overrides ("a.b=value"; value parsed as TOML, else as a string).
  static Config load(const std::filesystem::path& path,
                     const std::vector<std::string>& overrides = {});
  static Config parse(std::string_view text, const std::string& source_name,
                      const std::vector<std::string>& overrides = {});
  ~Config();
  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;
  Config(const Config&);

  bool has(std::string_view key) const;
  double get_double(std::string_view key, double def, double lo, double hi) const;
  std::int64_t get_int(std::string_view key, std::int64_t def, std::int64_t lo,
                       std::int64_t hi) const;
  bool get_bool(std::string_view key, bool def) const;
  std::string get_string(std::string_view key, std::string_view def,
                         std::initializer_list<std::string_view> allowed = {}) const;
  std::vector<double> get_doubles(std::string_view key, const std::vector<double>& def,
                                  std::size_t expected_size = 0) const;
  std::vector<std::string> get_strings(std::string_view key,
                                       const std::vector<std::string>& def) const;
  // Required variants: a missing key is an error.
  std::string require_string(std::string_view key,
                             std::initializer_list<std::string_view> allowed = {}) const;
  // A sub-table as its own Config (keys relative to it; tracking shared with the parent).
  Config table(std::string_view key) const;
  // An array of tables ([[phase]]); empty if absent.
  std::vector<Config> table_array(std::string_view key) const;
  // Names of the keys directly under a table (for maps such as [weights]).
  std::vector<std::string> keys(std::string_view key = "") const;
  // keys() in the order the file writes them (those of --set after, by name).
  std::vector<std::string> keys_in_file_order(std::string_view key = "") const;
  // The elements of the array at `key`, a key directly under this table taken whole (a quoted
  // "detect.threshold" is one key), as TOML literals ("0.002", "\"relu\"", "true"), each one
  // a value for --set; ConfigError naming file and line when it is not a non-empty array of
  // values. where_key(key): where that key is defined.
  std::vector<std::string> array_literals(std::string_view key) const;
  std::string where_key(std::string_view key) const;
  // A copy without the top-level table `key` (and without its keys' marks): the effective
  // configuration a sweep's variant runs, [sweep] removed.
  Config without(std::string_view key) const;

  // Throws ConfigError for every key present in the file that no getter asked for.
  void finish() const;

  // Where a key is defined: "file.toml:12" or "--set a.b=3".
  std::string where(std::string_view key) const;
  // The effective configuration (file plus overrides) as canonical TOML text.
  std::string canonical() const;
  // FNV-1a of canonical(), 16 hex digits.
  std::string hash_hex() const;
  const std::string& source_name() const;

 private:
  struct Shared;
  Config(std::shared_ptr<Shared> shared, const toml::table* root, std::string prefix);
  const toml::node* find(std::string_view key) const;
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  std::string full_key(std::string_view key) const;
  void mark(std::string_view key) const;

  std::shared_ptr<Shared> shared_;
  const toml::table* root_ = nullptr;
  std::string prefix_;
};

}  // namespace efference::config
