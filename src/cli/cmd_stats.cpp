// efference stats t1way|lincon|yuen FILE.csv: WRS2's robust tests on a group,value CSV.
// Output contract (other tools parse it): docs in src/stats/format.hpp.
#include <cstdio>
#include <string>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "stats/format.hpp"
#include "stats/groups_csv.hpp"
#include "stats/stats.hpp"

namespace efference::cli {
namespace {

struct Common {
  std::vector<stats::Sample> groups;
  double tr = 0.2, alpha = 0.05;
  bool json = true;
};

void declare(ArgParser& p, bool adjust) {
  p.positional("FILE.csv", "CSV with the header group,value (groups in order of first appearance)");
  p.option("tr", "TR", "trimming level in [0, 0.5)", "0.2");
  p.option("alpha", "A", "1 - confidence level of the intervals", "0.05");
  if (adjust) p.option("adjust", "M", "p adjustment across all pairs: holm | hochberg", "holm");
  p.format_option("json");
}

Common read(const ArgParser& p) {
  Common c;
  c.tr = p.get_double("tr");
  if (!(c.tr >= 0 && c.tr < 0.5)) throw UsageError("--tr must be in [0, 0.5), got " + p.get("tr"));
  c.alpha = p.get_double("alpha");
  if (!(c.alpha > 0 && c.alpha < 1))
    throw UsageError("--alpha must be in (0, 1), got " + p.get("alpha"));
  c.json = p.format() == "json";
  c.groups = stats::read_groups_csv(p.get("FILE.csv"));
  return c;
}

void print(const std::string& s) { std::fputs(s.c_str(), stdout); }

// The tests' errors name groups, not the file they came from: add it.
template <class F>
auto on_file(const ArgParser& p, F&& test) {
  try {
    return test();
  } catch (const InputError& e) {
    const std::string file = p.get("FILE.csv"), what = e.what();
    if (what.rfind(file, 0) == 0) throw;
    throw InputError(file + ": " + what);
  }
}

Registrar t1way_cmd{
    {"stats t1way", "robust one-way ANOVA on trimmed means (WRS2 t1way)", [](const Args& args) {
       ArgParser p("efference stats t1way FILE.csv [options]",
                   "Heteroscedastic one-way ANOVA on trimmed means with "
                   "Winsorized variances (Welch's ANOVA for --tr 0).\nJSON: "
                   "{\"F\",\"df1\",\"df2\",\"p_value\"}; p from the upper tail.");
       declare(p, false);
       if (!p.parse(args)) return 0;
       const Common c = read(p);
       const auto r = on_file(p, [&] { return stats::t1way(c.groups, c.tr); });
       print(c.json ? stats::to_json(r) : stats::to_text(r));
       return 0;
     }}};

Registrar lincon_cmd{
    {"stats lincon", "all pairwise trimmed-mean comparisons with Holm/Hochberg (WRS2 lincon)",
     [](const Args& args) {
       ArgParser p("efference stats lincon FILE.csv [options]",
                   "Yuen's test on every pair j<k, p adjusted across all pairs, simultaneous\n"
                   "intervals from the Studentized maximum modulus distribution (WRS2's table\n"
                   "where WRS2 uses it, the numeric quantile elsewhere).\nJSON: "
                   "{\"comparisons\":[{\"group1\",\"group2\",\"psihat\",\"se\",\"df\","
                   "\"ci_lower\",\"ci_upper\",\"p_value\",\"p_adjusted\"}]}");
       declare(p, true);
       if (!p.parse(args)) return 0;
       const Common c = read(p);
       stats::LinconOptions o;
       o.tr = c.tr;
       o.alpha = c.alpha;
       o.adjust = stats::parse_adjust(p.get("adjust"));
       const auto r = on_file(p, [&] { return stats::lincon(c.groups, o); });
       print(c.json ? stats::to_json(r) : stats::to_text(r));
       return 0;
     }}};

Registrar yuen_cmd{{"stats yuen", "two-sample trimmed-mean test (WRS2 yuen)", [](const Args& args) {
                      ArgParser p("efference stats yuen FILE.csv [options]",
                                  "Yuen's test of the first group against the second (Welch's "
                                  "t for --tr 0).\nJSON: {\"Tn\",\"df\",\"p_value\",\"diff\","
                                  "\"ci_lower\",\"ci_upper\"}; diff = first - second.");
                      declare(p, false);
                      if (!p.parse(args)) return 0;
                      const Common c = read(p);
                      if (c.groups.size() != 2)
                        throw InputError(p.get("FILE.csv") +
                                         ": yuen needs exactly 2 groups, found " +
                                         std::to_string(c.groups.size()));
                      const auto r = on_file(
                          p, [&] { return stats::yuen(c.groups[0], c.groups[1], c.tr, c.alpha); });
                      print(c.json ? stats::to_json(r) : stats::to_text(r));
                      return 0;
                    }}};

}  // namespace
}  // namespace efference::cli
