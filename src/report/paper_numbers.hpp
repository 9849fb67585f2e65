#pragma once
// The paper's published numbers (analysis/paper.toml): its omnibus tests, the M and SD of
// groups, and its statements on post-hoc comparisons, each with the place it stands in the
// paper.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace efference::report {

// A number as printed: its text, and the interval its rounding leaves ("0.009" is any value
// in [0.0085, 0.0095]; "< 0.0001" is [0, 0.0001)).
struct Printed {
  std::string text;
  double value = 0;
  double half_unit = 0;  // half of the last printed digit
  bool below = false;    // printed as "< value"
  int decimals = 0;      // digits after the point (of the mantissa when scientific)
  bool scientific = false;
  double lo() const { return below ? 0.0 : value - half_unit; }
  double hi() const { return below ? value : value + half_unit; }
};
// "245.343", "4.69e-05", "< 0.0001", "1.0". Throws InputError naming `where`.
Printed parse_printed(const std::string& text, const std::string& where);
// v written with the printed value's precision (same decimals, scientific if it was).
std::string format_like(double v, const Printed& like);

struct PaperGroup {
  std::string where;  // in the paper
  std::string name;   // as analyse labels groups: MIW, WS0..WS5; exp1, exp2, ...
  std::optional<Printed> M, SD;
};

// One statement on a post-hoc comparison of groups a and b (Holm-adjusted): a printed p,
// a table's mark, or a claim without a number.
struct PaperPair {
  std::string where;
  std::string a, b;
  std::optional<Printed> p;
  std::string mark;                 // "n.s.", "*", "**", "***" as printed, or empty
  std::optional<bool> significant;  // the text's claim, or empty
  std::string larger;               // the group the text says has the larger mean, or empty
  // The group the text implies has the larger mean without saying so ("WS2 performed equally
  // well as the dynamic MIW", of a phase whose other sets differ from it), or empty.
  std::string implied;
};

struct PaperTest {
  std::string where;
  std::string what;        // "markers" or "val_loss", as analyse's TestBlock::what
  std::string experiment;  // as TestBlock::experiment: "4", "1,2,3"
  int phase = 0;
  std::optional<Printed> F, df1, df2, p;
  std::optional<bool> significant;  // the text's claim where no p is printed
  std::vector<PaperGroup> groups;
  std::vector<PaperPair> pairs;
};

struct PaperNumbers {
  std::string source;  // file name as given
  std::string hash;    // config hash of the file's content (Config::hash_hex)
  double alpha = 0.05;
  std::vector<PaperTest> tests;
};

// Throws ConfigError (file, line, key) for an unknown key, a missing one, a malformed
// number or a pair with not exactly one of p, mark, significant.
PaperNumbers parse_paper_numbers(std::string_view text, const std::string& name);
PaperNumbers read_paper_numbers(const std::filesystem::path& path);

// The paper's own significance of a pair statement: from p, mark or claim.
bool pair_significant(const PaperPair& s, double alpha);
// The paper's significance of a test: from its printed p, else its claim; empty if neither.
std::optional<bool> test_significant(const PaperTest& t, double alpha);

}  // namespace efference::report
