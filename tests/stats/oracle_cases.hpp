#pragma once
// Discovery of the WRS2 reference vectors at run time: the cases kept in the repository
// (tests/data/stats-oracle, always), and any further case in ../shared/stats-oracle where a
// team machine has that folder, so cases added there later (in the same format) are
// exercised without a rebuild.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace efference::testing {

using Json = nlohmann::json;

struct OracleCase {
  std::string name;
  std::filesystem::path csv, json_path;
  Json json;
  bool in_repository = true;  // false: an extra case from ../shared
};

std::filesystem::path oracle_dir();  // tests/data/stats-oracle
// Every cNN_*.json with its .csv, sorted by name: the repository's, then those of
// ../shared/stats-oracle whose names the repository lacks.
std::vector<OracleCase> load_oracle_cases();

// A number, or the oracle's strings "NaN", "Infinity", "-Infinity" for non-finite values.
double number(const Json& j);
std::vector<double> numbers(const Json& array);

// |a - b| <= tol * scale, scale defaulting to |b|; NaN matches NaN, inf matches inf.
bool close_rel(double a, double b, double tol, double scale = -1);

// The README's ill-conditioned kind of case (values near 1e6 that differ by 1e-3): a 1-ulp
// change in a trimmed mean moves differences of means by more than 1e-12 relative there.
// Returns max|trimmed mean| / spread of trimmed means.
double mean_conditioning(const Json& per_group);

}  // namespace efference::testing
