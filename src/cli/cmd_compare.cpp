// efference compare DIR --paper analysis/paper.toml --out OUT: the paper beside a
// reproduction.
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/args.hpp"
#include "core/error.hpp"
#include "core/stop.hpp"
#include "report/compare.hpp"
#include "report/html_report.hpp"
#include "report/sweep_compare.hpp"

namespace efference::cli {
namespace {

Registrar compare_cmd{
    {"compare", "the paper's published numbers beside a reproduction's, and its figures",
     [](const Args& args) {
       ArgParser p(
           "efference compare DIR --paper analysis/paper.toml --out OUT [options]",
           "Reads DIR/metrics.csv and DIR/*/metrics.csv (e.g. DIR/exp1/metrics.csv ..\n"
           "DIR/exp7/metrics.csv), runs the tests of `efference analyse` on them together, and\n"
           "writes OUT/findings.md, findings.csv and findings.tex: one row per claim of the\n"
           "paper (each omnibus test, MIW-vs-WS pair, validation-loss ordering and qualitative\n"
           "claim) with one verdict: holds, reversed, does not hold, ceiling or no data; the\n"
           "tally by verdict is the first line printed. OUT/compare.md, compare.csv and\n"
           "compare.tex: one row per number the paper prints (the numbers file), the paper's\n"
           "value and ours, whether it holds and whether it follows from the paper's own other\n"
           "numbers (e.g. its p from its F and df). OUT/figures/ holds the paper's Figs. 3, 4\n"
           "and 7-10 (PDF, SVG, PNG; analysis/figures.py, with Debian's python3-matplotlib).\n"
           "With DIR/<job>/exp1/run00/checkpoint.bin and DIR/data/ds1-*.h5 at hand,\n"
           "OUT/sequence/ holds Figs. 5 and 6 of that run (as `efference sequence`); without,\n"
           "the Figs. 5/6 finding reads DIR/sequence/frames.csv if present. OUT/report.html is\n"
           "the page to open: the findings coloured by verdict, the figures inline, and each\n"
           "job folder's seed, config hash, revision, libraries, runs and stage times (from\n"
           "its job.toml and stages.csv). OUT is replaced in one rename.\n"
           "On a sweep's output (DIR/sweep.csv, or sweeps one level down: `efference run` of a\n"
           "job with [sweep]) it writes OUT/robustness.{md,csv,tex}, each finding's verdict per\n"
           "variant, and OUT/figures/robustness.* (src/report/sweep_compare.hpp).");
       p.positional("DIR", "a reproduction's output: metrics.csv files in DIR or one level down");
       p.option("paper", "FILE", "the paper's numbers (analysis/paper.toml)");
       p.option("out", "OUT", "output directory, replaced as a whole");
       p.option("tr", "TR", "trimming level of our tests (the paper's df imply 0.1)", "0.1");
       p.option("python", "PATH", "interpreter for the figure script (sees python3-matplotlib)",
                "/usr/bin/python3");
       p.flag("no-figures", "write the tables only");
       p.flag("no-sequence", "do not run the model of exp. 1's run 0 (Figs. 5 and 6)");
       if (!p.parse(args)) return 0;
       if (!p.has("paper")) throw UsageError("missing --paper FILE (see --help)");
       if (!p.has("out")) throw UsageError("missing --out OUT (see --help)");
       report::CompareOptions o;
       o.analyse.tr = p.get_double("tr");
       if (!(o.analyse.tr >= 0 && o.analyse.tr < 0.5))
         throw UsageError("--tr must be in [0, 0.5), got " + p.get("tr"));
       o.python = p.get("python");
       o.figures = !p.flag_set("no-figures");
       o.sequence = !p.flag_set("no-sequence");
       install_stop_handler();  // SIGTERM, SIGINT, SIGHUP: the script stopped, exit 75
       if (report::is_sweep_output(p.get("DIR"))) {
         const report::SweepCompareOutcome r =
             report::compare_sweep(p.get("DIR"), p.get("paper"), p.get("out"), o);
         for (const auto& v : r.variants)
           std::printf("%s: %s\n", v.name.c_str(),
                       report::tally_line(report::tally(v.findings)).c_str());
         if (!r.figures_note.empty())
           std::fprintf(stderr, "efference compare: %s\n", r.figures_note.c_str());
         std::printf(
             "wrote %zu files under %s (robustness.md: each finding's verdict per "
             "variant)\n",
             r.written.size(), p.get("out").c_str());
         return 0;
       }
       const report::CompareOutcome r =
           report::compare_reproduction(p.get("DIR"), p.get("paper"), p.get("out"), o);
       std::printf("%s\n", report::tally_line(report::tally(r.findings)).c_str());
       const report::RowCounts c = report::count_rows(r.table);
       std::printf(
           "per printed number (compare.md): %zu rows, holds %d yes, %d no, %d not a "
           "finding or not reproduced\n",
           r.table.rows.size(), c.holds, c.fails, c.not_a_finding);
       const auto bad = report::inconsistent_rows(r.table);
       std::printf("%zu printed values do not follow from the paper's own numbers:\n", bad.size());
       for (const auto* row : bad)
         std::printf("  %s: %s %s printed %s: %s\n", row->where.c_str(), row->item.c_str(),
                     row->quantity.c_str(), row->paper.c_str(), row->note.c_str());
       std::fprintf(stderr, "efference compare: %s\n", r.sequence_note.c_str());
       if (!r.figures_note.empty())
         std::fprintf(stderr, "efference compare: %s\n", r.figures_note.c_str());
       std::printf("wrote %zu files under %s\n", r.written.size(), p.get("out").c_str());
       std::printf("report: %s\n",
                   (std::filesystem::path(p.get("out")) / report::kReportFile).c_str());
       return 0;
     }}};

}  // namespace
}  // namespace efference::cli
