#include "oracle_cases.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace efference::testing {

std::filesystem::path oracle_dir() {
  return std::filesystem::path(EFFERENCE_SHARED_DIR) / "stats-oracle";
}

std::vector<OracleCase> load_oracle_cases() {
  std::vector<OracleCase> out;
  for (const auto& e : std::filesystem::directory_iterator(oracle_dir())) {
    const auto& p = e.path();
    if (p.extension() != ".json" || p.filename().string().rfind('c', 0) != 0) continue;
    OracleCase c;
    c.name = p.stem().string();
    c.json_path = p;
    c.csv = p;
    c.csv.replace_extension(".csv");
    if (!std::filesystem::exists(c.csv)) throw std::runtime_error("no CSV for " + p.string());
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    c.json = parse_json(ss.str());
    out.push_back(std::move(c));
  }
  std::sort(out.begin(), out.end(),
            [](const OracleCase& a, const OracleCase& b) { return a.name < b.name; });
  return out;
}

bool close_rel(double a, double b, double tol, double scale) {
  if (std::isnan(b)) return std::isnan(a);
  if (std::isinf(b)) return a == b;
  if (scale < 0) scale = std::abs(b);
  return std::abs(a - b) <= tol * scale;
}

double mean_conditioning(const Json& per_group) {
  const std::vector<double> tm = per_group["trimmed_mean"].numbers();
  double mx = 0, lo = tm[0], hi = tm[0];
  for (double v : tm) {
    mx = std::max(mx, std::abs(v));
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return hi > lo ? mx / (hi - lo) : 1.0;
}

}  // namespace efference::testing
