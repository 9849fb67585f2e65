#pragma once
// Robust one-way tests on trimmed means (Wilcox; the R package WRS2): t1way, lincon, yuen.
// Formulas follow tests/data/stats-oracle/README.md exactly; the WRS2 function each one
// reproduces is named beside it. p-values are computed in the upper tail (complement), so a
// tiny p is reported accurately where WRS2 prints 0. A test whose preconditions fail throws
// efference::InputError with WRS2's explanation (or a clearer one where WRS2 gives none).
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace efference::stats {

// One group of observations, in the order the caller wants the groups compared.
struct Sample {
  std::string label;
  std::vector<double> values;
};

// Per-group quantities every test uses. g = floor(tr*n), h = n - 2g.
struct GroupSummary {
  std::string label;
  std::size_t n = 0, g = 0, h = 0;
  double trimmed_mean = 0;         // R mean(x, trim = tr), correctly rounded in practice
  double winsorized_variance = 0;  // WRS2 winvar(): var() of the Winsorized sample
  double winsorized_mean = 0;
  double d = 0;     // (n-1) s2_w / (h(h-1)): squared standard error of the trimmed mean
  double mean = 0;  // plain mean and SD (denominator n-1), reported beside the test
  double sd = 0;
};

// Both throw InputError when x is empty or tr is outside [0, 0.5).
double trimmed_mean(std::span<const double> x, double tr);
double winsorized_variance(std::span<const double> x, double tr);
// Throws InputError for n < 2 (no variance) or tr outside [0, 0.5).
GroupSummary summarize(const Sample& s, double tr);

// WRS2 t1way: heteroscedastic one-way ANOVA on trimmed means (Welch's ANOVA when tr = 0).
struct T1wayResult {
  double F = 0, df1 = 0, df2 = 0;
  double p_value = 0;  // upper tail of F(df1, df2) at F
  double u = 0, xtilde = 0, A = 0, B = 0;
  double tr = 0;
  std::vector<GroupSummary> groups;
};
// Needs J >= 2 groups of n >= 2; a Winsorized variance of 0 is WRS2's error.
T1wayResult t1way(const std::vector<Sample>& groups, double tr = 0.2);

// P(X > F) for X ~ F(df1, df2), computed as the complement so that a tiny p keeps its
// digits; 1 for F <= 0. t1way's p, and the recheck of a printed F(df1, df2) = F, p.
double f_upper_tail(double F, double df1, double df2);

// Familywise adjustment of the pairwise p-values (R p.adjust). The paper used Holm;
// WRS2's lincon defaults to Hochberg.
enum class Adjust { holm, hochberg };
std::vector<double> p_adjust(std::span<const double> p, Adjust method);
Adjust parse_adjust(const std::string& name);  // "holm" | "hochberg", UsageError otherwise
const char* adjust_name(Adjust a);

// Where lincon's simultaneous-interval critical value comes from.
enum class CritMethod {
  // As WRS2 1.1-7: C = 1 -> qt(1 - alpha/2, df); 2 <= C <= 28 and alpha in {.05, .01} ->
  // WRS2's interpolated smmcrit/smmcrit01 table (typos included); otherwise (where WRS2
  // runs a Monte Carlo that only R can reproduce) the numeric SMM quantile.
  wrs2,
  // The Studentized maximum modulus quantile computed from the distribution, always.
  numeric,
};

struct Comparison {
  std::size_t index1 = 0, index2 = 0;  // 0-based positions in the group list, index1 < index2
  std::string group1, group2;
  double psihat = 0;  // trimmed mean group1 - trimmed mean group2
  double se = 0, t = 0, df = 0, crit = 0;
  double ci_lower = 0, ci_upper = 0;
  double p_value = 0;     // 2 * upper tail of t(df) at |t|
  double p_adjusted = 0;  // across all pairs
};

struct LinconOptions {
  double tr = 0.2;
  double alpha = 0.05;
  Adjust adjust = Adjust::holm;
  CritMethod crit = CritMethod::wrs2;
};

struct LinconResult {
  std::vector<Comparison> comparisons;  // all pairs j < k in lexicographic order
  std::vector<GroupSummary> groups;
  std::string crit_source;  // how crit was obtained, for the record
  LinconOptions options;
};
// Every pair of distinct df needs its own numeric SMM quantile (about 1 ms each, 100 groups
// in about 5 s on one core); beyond this many groups lincon refuses rather than run for
// minutes.
inline constexpr std::size_t kLinconMaxGroups = 150;
// Throws InputError if a pair has df < 2 (naming the groups), both groups of a pair have
// Winsorized variance 0 (df undefined), or there are more than kLinconMaxGroups groups.
LinconResult lincon(const std::vector<Sample>& groups, const LinconOptions& opt = {});

// WRS2 yuen: two-sample trimmed t test (Welch's t test when tr = 0).
struct YuenResult {
  double Tn = 0;  // |diff| / se
  double df = 0;
  double p_value = 0;  // 2 * upper tail of t(df) at Tn
  double diff = 0;     // trimmed mean a - trimmed mean b
  double se = 0;
  double ci_lower = 0, ci_upper = 0;  // diff -/+ qt(1 - alpha/2, df) * se
  double tr = 0, alpha = 0;
  std::vector<GroupSummary> groups;
};
// Throws InputError if both groups have Winsorized variance 0 (WRS2 returns NaN there).
YuenResult yuen(const Sample& a, const Sample& b, double tr = 0.2, double alpha = 0.05);

// Studentized maximum modulus distribution with C comparisons and nu degrees of freedom:
// P(max_i |Z_i| <= c * s), Z_i iid N(0,1), s = chi_nu / sqrt(nu) independent of Z:
//   cdf(c) = integral_0^inf [2 Phi(c s) - 1]^C f_s(s) ds.
// nu = +infinity gives [2 Phi(c) - 1]^C.
double smm_cdf(double c, int C, double nu);
double smm_quantile(double p, int C, double nu);  // the c with smm_cdf(c) = p
// WRS2 smmcrit (alpha = .05) / smmcrit01 (alpha = .01): table at
// nu in {2..12,14,16,18,20,24,30,40,60,200}, linear in 1/nu, nu >= 200 -> the 200 row.
// C = 1 gives qt(1 - alpha/2, nu). Needs 1 <= C <= 28, nu >= 2, alpha in {.05, .01}.
double smmcrit_wrs2(double nu, int C, double alpha);
bool smmcrit_wrs2_covers(int C, double alpha);

}  // namespace efference::stats
