#include "experiment/sweep.hpp"

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <set>

#include "core/error.hpp"
#include "report/cells.hpp"
#include "report/run_record.hpp"

namespace efference::experiment {
namespace {

constexpr const char* kModeKey = "mode";

// A float literal in its shortest form that reads back as the same double
// ("0.00050000000000000001" -> "0.0005"); other literals as they are.
std::string shortest(const std::string& literal) {
  char* end = nullptr;
  const double d = std::strtod(literal.c_str(), &end);
  if (end != literal.c_str() + literal.size() || literal.find_first_of(".eE") == std::string::npos)
    return literal;
  char buf[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, d);
    if (std::strtod(buf, nullptr) == d) break;
  }
  return buf;
}

// "0.002" -> "0.002", "\"relu\"" -> "relu"; anything outside the safe set -> "_".
std::string name_part(const std::string& literal) {
  std::string v = shortest(literal);
  if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
  for (char& c : v) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '+' || c == '-' || c == '_';
    if (!safe) c = '_';
  }
  return v;
}

std::string last_component(const std::string& key) { return key.substr(key.rfind('.') + 1); }

// Each key's label in the names: its last component, or the whole key where two share one.
std::vector<std::string> labels(const std::vector<std::string>& keys) {
  std::map<std::string, int> count;
  for (const auto& k : keys) ++count[last_component(k)];
  std::vector<std::string> out;
  out.reserve(keys.size());
  for (const auto& k : keys) out.push_back(count[last_component(k)] > 1 ? k : last_component(k));
  return out;
}

// The value index of every key for each variant: grid in row-major order (the last key
// fastest), zip side by side.
std::vector<std::vector<std::size_t>> combinations(const std::vector<std::size_t>& sizes,
                                                   bool zip) {
  std::vector<std::vector<std::size_t>> out;
  if (zip) {
    for (std::size_t i = 0; i < sizes.front(); ++i) out.emplace_back(sizes.size(), i);
    return out;
  }
  std::vector<std::size_t> at(sizes.size(), 0);
  while (true) {
    out.push_back(at);
    std::size_t k = sizes.size();
    while (k > 0 && ++at[k - 1] == sizes[k - 1]) at[--k] = 0;
    if (k == 0) return out;
  }
}

}  // namespace

bool has_sweep(const config::Config& cfg) { return cfg.has("sweep"); }

Sweep read_sweep(const config::Config& cfg,
                 const std::function<VariantHashes(const std::vector<std::string>&)>& hashes) {
  Sweep s;
  const config::Config t = cfg.table("sweep");
  s.mode = t.get_string(kModeKey, "grid", {"grid", "zip"});
  std::vector<std::vector<std::string>> values;
  std::vector<std::size_t> sizes;
  for (const std::string& k : t.keys_in_file_order()) {
    if (k == kModeKey) continue;
    const auto dot = k.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == k.size() || k.rfind("sweep.", 0) == 0)
      throw ConfigError(t.where_key(k) + ": sweep key '" + k +
                        "' must name a key of the job as \"TABLE.KEY\" (quoted), e.g. "
                        "\"detect.threshold\"");
    s.keys.push_back(k);
    values.push_back(t.array_literals(k));
    sizes.push_back(values.back().size());
  }
  if (s.keys.empty())
    throw ConfigError(cfg.where("sweep") +
                      ": [sweep] names no key to vary (\"TABLE.KEY\" = [...])");
  const bool zip = s.mode == "zip";
  for (std::size_t i = 1; zip && i < sizes.size(); ++i)
    if (sizes[i] != sizes[0])
      throw ConfigError(t.where_key(s.keys[i]) + ": zip sweep: '" + s.keys[i] + "' has " +
                        std::to_string(sizes[i]) + " values, '" + s.keys[0] + "' has " +
                        std::to_string(sizes[0]) + "; zipped lists must be of one length");
  const std::vector<std::string> label = labels(s.keys);
  std::map<std::string, int> first_of_training;
  std::set<std::string> names;
  for (const auto& at : combinations(sizes, zip)) {
    SweepVariant v;
    for (std::size_t k = 0; k < s.keys.size(); ++k) {
      const std::string& literal = values[k][at[k]];
      // The shortest form reads back as the same value: the same configuration and hash.
      v.settings.push_back(s.keys[k] + "=" + shortest(literal));
      v.name += (k ? "," : "") + label[k] + "=" + name_part(literal);
    }
    if (!names.insert(v.name).second)
      throw ConfigError(cfg.where("sweep") + ": two variants are both named '" + v.name +
                        "' (values that differ only in characters a folder name cannot hold)");
    std::tie(v.config_hash, v.training_hash) = hashes(v.settings);
    const auto [it, fresh] =
        first_of_training.emplace(v.training_hash, static_cast<int>(s.variants.size()));
    if (!fresh) v.parent = it->second;
    s.variants.push_back(std::move(v));
  }
  return s;
}

config::Config variant_config(const std::filesystem::path& job_file,
                              const std::vector<std::string>& overrides,
                              const std::vector<std::string>& settings) {
  std::vector<std::string> all = overrides;
  all.insert(all.end(), settings.begin(), settings.end());
  return config::Config::load(job_file, all).without("sweep");
}

std::string sweep_csv(const Sweep& s) {
  std::string out = std::string(report::kSweepHeader) + "\n";
  for (const SweepVariant& v : s.variants) {
    std::string settings;
    for (const std::string& x : v.settings) settings += (settings.empty() ? "" : ";") + x;
    const std::string parent =
        v.detection_only() ? s.variants[static_cast<std::size_t>(v.parent)].name : "-";
    out += report::csv_cell(v.name);
    out += v.detection_only() ? ",detection-only," : ",trained,";
    out += report::csv_cell(parent);
    out += "," + v.config_hash + "," + v.training_hash + ",";
    out += report::csv_cell(settings);
    out += "\n";
  }
  return out;
}

}  // namespace efference::experiment
