#include "stats/format.hpp"

#include <cmath>
#include <cstdio>

namespace efference::stats {
namespace {

std::string g(double v, const char* f = "%.6g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string groups_text(const std::vector<GroupSummary>& gs, double tr) {
  std::string s = "group            n   trimmed mean (tr=" + g(tr) + ")   Winsorized var\n";
  for (const GroupSummary& x : gs) {
    char b[256];
    std::snprintf(b, sizeof b, "%-12s %5zu   %-22.10g %.10g\n", x.label.c_str(), x.n,
                  x.trimmed_mean, x.winsorized_variance);
    s += b;
  }
  return s;
}

}  // namespace

std::string json_number(double v) {
  if (std::isnan(v)) return "\"NaN\"";
  if (std::isinf(v)) return v > 0 ? "\"Infinity\"" : "\"-Infinity\"";
  return g(v, "%.17g");
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

std::string to_json(const T1wayResult& r) {
  return "{\"F\":" + json_number(r.F) + ",\"df1\":" + json_number(r.df1) +
         ",\"df2\":" + json_number(r.df2) + ",\"p_value\":" + json_number(r.p_value) + "}\n";
}

std::string to_json(const LinconResult& r) {
  std::string s = "{\"comparisons\":[";
  for (std::size_t i = 0; i < r.comparisons.size(); ++i) {
    const Comparison& c = r.comparisons[i];
    if (i) s += ",";
    s += "\n{\"group1\":" + json_string(c.group1) + ",\"group2\":" + json_string(c.group2) +
         ",\"psihat\":" + json_number(c.psihat) + ",\"se\":" + json_number(c.se) +
         ",\"df\":" + json_number(c.df) + ",\"ci_lower\":" + json_number(c.ci_lower) +
         ",\"ci_upper\":" + json_number(c.ci_upper) + ",\"p_value\":" + json_number(c.p_value) +
         ",\"p_adjusted\":" + json_number(c.p_adjusted) + "}";
  }
  return s + "\n]}\n";
}

std::string to_json(const YuenResult& r) {
  return "{\"Tn\":" + json_number(r.Tn) + ",\"df\":" + json_number(r.df) +
         ",\"p_value\":" + json_number(r.p_value) + ",\"diff\":" + json_number(r.diff) +
         ",\"ci_lower\":" + json_number(r.ci_lower) + ",\"ci_upper\":" + json_number(r.ci_upper) +
         "}\n";
}

std::string to_text(const T1wayResult& r) {
  return groups_text(r.groups, r.tr) + "\nHeteroscedastic one-way ANOVA for trimmed means\n" +
         "F(" + g(r.df1) + ", " + g(r.df2, "%.3f") + ") = " + g(r.F, "%.4f") +
         ", p = " + g(r.p_value, "%.4g") + "\n";
}

std::string to_text(const LinconResult& r) {
  std::string s = groups_text(r.groups, r.options.tr);
  s += "\nPairwise comparisons of trimmed means (p adjusted: " +
       std::string(adjust_name(r.options.adjust)) + "; " + g(100.0 * (1.0 - r.options.alpha)) +
       "% simultaneous CI, crit: " + r.crit_source + ")\n";
  char b[512];
  std::snprintf(b, sizeof b, "%-10s %-10s %12s %10s %9s %12s %12s %11s %11s\n", "group1", "group2",
                "psihat", "se", "df", "ci_lower", "ci_upper", "p", "p_adj");
  s += b;
  for (const Comparison& c : r.comparisons) {
    std::snprintf(b, sizeof b, "%-10s %-10s %12.6g %10.4g %9.3f %12.6g %12.6g %11.4g %11.4g\n",
                  c.group1.c_str(), c.group2.c_str(), c.psihat, c.se, c.df, c.ci_lower, c.ci_upper,
                  c.p_value, c.p_adjusted);
    s += b;
  }
  return s;
}

std::string to_text(const YuenResult& r) {
  return groups_text(r.groups, r.tr) + "\nYuen's test on trimmed means: " + r.groups[0].label +
         " - " + r.groups[1].label + " = " + g(r.diff) + ", " + g(100.0 * (1.0 - r.alpha)) +
         "% CI [" + g(r.ci_lower) + ", " + g(r.ci_upper) + "]\n" + "Tn = " + g(r.Tn, "%.4f") +
         ", df = " + g(r.df, "%.3f") + ", p = " + g(r.p_value, "%.4g") + "\n";
}

}  // namespace efference::stats
