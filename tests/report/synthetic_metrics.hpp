#pragma once
// A small metrics file with a known structure: exp 1 where WS5 is clearly worse than MIW and
// the other sets equal to it; exp 4 with a phase whose WS3 has a single value; exp 6 with
// identical conditions (F = 0, p = 1); val_loss for exps 1, 2, 3 far apart, exp 6 alone.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

namespace efference::testing {

// Deterministic noise in [-1, 1] without an RNG.
inline double wiggle(int i) { return std::sin(12.9898 * i + 4.1414 * std::sin(0.731 * i)); }

inline std::string synthetic_metrics() {
  std::string s = "experiment,phase,run,epoch,condition,metric,value\n";
  auto row = [&](const std::string& e, int ph, int r, int ep, const std::string& c,
                 const std::string& m, double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", v);
    s += e + "," + std::to_string(ph) + "," + std::to_string(r) + "," + std::to_string(ep) + "," +
         c + "," + m + "," + b + "\n";
  };
  const char* conds[] = {"raw", "MIW", "WS0", "WS1", "WS2", "WS3", "WS4", "WS5"};
  int k = 0;
  for (int r = 0; r < 10; ++r)
    for (int ep = 0; ep < 10; ++ep) {
      for (int c = 0; c < 8; ++c) {
        const std::string cond = conds[c];
        const double shift = c == 0 ? 0.0 : (cond == "WS5" ? 0.15 : 0.45);
        row("1", 0, r, ep, cond, "markers", 2.0 + shift + 0.2 * wiggle(++k));
        row("6", 0, r, ep, cond, "markers", 3.0 + (c == 0 ? 0.0 : 0.3) + 0.1 * wiggle(r * 10 + ep));
        for (int ph = 0; ph < 2; ++ph) {
          if (ph == 1 && cond == "WS3" && (r > 0 || ep > 0)) continue;
          row("4", ph, r, ep, cond, "markers", 1.0 + shift * (ph + 1) + 0.3 * wiggle(++k));
        }
      }
      row("1", 0, r, ep, "-", "val_loss", 4.7e-5 + 1e-5 * wiggle(++k));
      row("2", 0, r, ep, "-", "val_loss", 8.3e-5 + 1e-5 * wiggle(++k));
      row("3", 0, r, ep, "-", "val_loss", 3.8e-4 + 3e-5 * wiggle(++k));
      row("6", 0, r, ep, "-", "val_loss", 1e-4 + 1e-5 * wiggle(++k));
      row("1", 0, r, ep, "-", "train_loss", 1e-4 + 1e-5 * wiggle(++k));
    }
  return s;
}

// The synthetic rows as `efference run` leaves a reproduction: DIR/exp<E>/metrics.csv.
inline void write_synthetic_reproduction(const std::filesystem::path& dir) {
  const std::string rows = synthetic_metrics();
  std::size_t pos = rows.find('\n') + 1;
  const std::string header = rows.substr(0, pos);
  std::map<std::string, std::string> by_exp;
  while (pos < rows.size()) {
    const std::size_t end = rows.find('\n', pos);
    const std::string line = rows.substr(pos, end - pos + 1);
    by_exp[line.substr(0, line.find(','))] += line;
    pos = end + 1;
  }
  for (const auto& [e, body] : by_exp) {
    std::filesystem::create_directories(dir / ("exp" + e));
    std::ofstream(dir / ("exp" + e) / "metrics.csv") << header << body;
  }
}

}  // namespace efference::testing
