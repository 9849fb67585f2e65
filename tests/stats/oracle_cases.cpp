#include "oracle_cases.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>

namespace efference::testing {
namespace {

void add_cases(const std::filesystem::path& dir, bool in_repository, std::vector<OracleCase>& out) {
  std::set<std::string> have;
  for (const OracleCase& c : out) have.insert(c.name);
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const auto& p = e.path();
    if (p.extension() != ".json" || p.filename().string().rfind('c', 0) != 0) continue;
    if (have.count(p.stem().string())) continue;
    OracleCase c;
    c.name = p.stem().string();
    c.json_path = p;
    c.csv = p;
    c.csv.replace_extension(".csv");
    c.in_repository = in_repository;
    if (!std::filesystem::exists(c.csv)) throw std::runtime_error("no CSV for " + p.string());
    std::ifstream in(p);
    c.json = Json::parse(in);
    out.push_back(std::move(c));
  }
}

}  // namespace

std::filesystem::path oracle_dir() {
  return std::filesystem::path(EFFERENCE_SOURCE_DIR) / "tests" / "data" / "stats-oracle";
}

std::vector<OracleCase> load_oracle_cases() {
  std::vector<OracleCase> out;
  add_cases(oracle_dir(), true, out);
  const auto shared = std::filesystem::path(EFFERENCE_SHARED_DIR) / "stats-oracle";
  if (std::filesystem::is_directory(shared)) add_cases(shared, false, out);
  std::sort(out.begin(), out.end(),
            [](const OracleCase& a, const OracleCase& b) { return a.name < b.name; });
  return out;
}

double number(const Json& j) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string& s = j.get_ref<const std::string&>();
    if (s == "NaN") return std::numeric_limits<double>::quiet_NaN();
    if (s == "Infinity") return std::numeric_limits<double>::infinity();
    if (s == "-Infinity") return -std::numeric_limits<double>::infinity();
  }
  throw std::runtime_error("oracle JSON: not a number: " + j.dump());
}

std::vector<double> numbers(const Json& array) {
  std::vector<double> v;
  for (const Json& e : array) v.push_back(number(e));
  return v;
}

bool close_rel(double a, double b, double tol, double scale) {
  if (std::isnan(b)) return std::isnan(a);
  if (std::isinf(b)) return a == b;
  if (scale < 0) scale = std::abs(b);
  return std::abs(a - b) <= tol * scale;
}

double mean_conditioning(const Json& per_group) {
  const std::vector<double> tm = numbers(per_group.at("trimmed_mean"));
  double mx = 0, lo = tm[0], hi = tm[0];
  for (double v : tm) {
    mx = std::max(mx, std::abs(v));
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return hi > lo ? mx / (hi - lo) : 1.0;
}

}  // namespace efference::testing
