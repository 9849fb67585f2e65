// efference analyse METRICS.csv --out DIR: the paper's statistics and tables.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "core/stop.hpp"
#include "report/output_set.hpp"
#include "report/report.hpp"

namespace efference::cli {
namespace {

Registrar analyse_cmd{
    {"analyse", "the paper's Welch tests, Holm post-hoc comparisons and tables from metrics.csv",
     [](const Args& args) {
       ArgParser p(
           "efference analyse METRICS.csv [MORE.csv ...] --out DIR [options]",
           "Per experiment and phase: marker counts minus the mean raw baseline, compared\n"
           "across MIW and WS0..WS5 (t1way; where significant lincon with Holm across all\n"
           "pairs), and where the rows hold schedules (ramp_WSa_WSb, switch_WSa_WSb) the same\n"
           "test again with them beside MIW and WS0..WS5; validation loss across exps 1-3 and\n"
           "6 vs 7. Writes DIR/tables/ (tests.csv, groups.csv, posthoc.csv, *.tex, summary.txt)\n"
           "and DIR/figures/ (per-epoch PNG plots of losses, markers, weights). DIR holds these\n"
           "two and nothing else: it is replaced as a whole in one rename. Format of the input:\n"
           "analysis/METRICS.md.");
       p.positional("METRICS.csv",
                    "tidy metrics: experiment,phase,run,epoch,condition,metric,value; more files "
                    "are analysed together (e.g. out/exp*/metrics.csv)",
                    true, true);
       p.option("out", "DIR",
                "output directory (tables/ and figures/ inside), replaced as a whole");
       p.option("tr", "TR", "trimming level (the paper's df imply 0.1)", "0.1");
       p.option("alpha", "A", "significance level", "0.05");
       if (!p.parse(args)) return 0;
       if (!p.has("out")) throw UsageError("missing --out DIR (see --help)");
       report::AnalyseOptions o;
       o.tr = p.get_double("tr");
       if (!(o.tr >= 0 && o.tr < 0.5))
         throw UsageError("--tr must be in [0, 0.5), got " + p.get("tr"));
       o.alpha = p.get_double("alpha");
       if (!(o.alpha > 0 && o.alpha < 1))
         throw UsageError("--alpha must be in (0, 1), got " + p.get("alpha"));
       std::vector<std::filesystem::path> files_in;
       for (const auto& f : p.all("METRICS.csv")) files_in.emplace_back(f);
       check_output_path(p.get("out"), files_in);
       install_stop_handler();  // SIGTERM, SIGINT, SIGHUP: temporaries removed, exit 75
       const OutputLock lock = OutputLock::existing(p.get("out"), "efference analyse");
       const auto rows = metrics::read_csvs(files_in);
       const report::Analysis a = report::analyse(rows, o);
       const report::WrittenSet w = report::write_analysis(a, rows, p.get("out"));
       std::fputs(report::summary_text(a).c_str(), stdout);
       std::printf("\nwrote %zu files under %s/tables and %zu under %s/figures\n", w.tables.size(),
                   p.get("out").c_str(), w.figures.size(), p.get("out").c_str());
       return 0;
     }}};

}  // namespace
}  // namespace efference::cli
