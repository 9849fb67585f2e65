#pragma once
// Discovery of the WRS2 reference vectors in ../shared/stats-oracle at run time, so cases
// added to that folder later (in the same format) are exercised without a rebuild.
#include <filesystem>
#include <string>
#include <vector>

#include "mini_json.hpp"

namespace efference::testing {

struct OracleCase {
  std::string name;
  std::filesystem::path csv, json_path;
  Json json;
};

std::filesystem::path oracle_dir();
std::vector<OracleCase> load_oracle_cases();  // every cNN_*.json with its .csv, sorted

// |a - b| <= tol * scale, scale defaulting to |b|; NaN matches NaN, inf matches inf.
bool close_rel(double a, double b, double tol, double scale = -1);

// The README's ill-conditioned kind of case (values near 1e6 that differ by 1e-3): a 1-ulp
// change in a trimmed mean moves differences of means by more than 1e-12 relative there.
// Returns max|trimmed mean| / spread of trimmed means.
double mean_conditioning(const Json& per_group);

}  // namespace efference::testing
