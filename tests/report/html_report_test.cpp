// The report page's pieces: escaping, inlined SVG, the run records it reads, and the page of
// a small Findings (verdict classes, figures or their absence, "not recorded").
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/scratch.hpp"
#include "report/html_report.hpp"
#include "report/run_record.hpp"

namespace efference::report {
namespace {

TEST(HtmlReport, EscapesMarkup) {
  EXPECT_EQ(html_escape("a < b & c > \"d\" 'e'"),
            "a &lt; b &amp; c &gt; &quot;d&quot; &#39;e&#39;");
  EXPECT_EQ(html_escape("plain"), "plain");
}

TEST(HtmlReport, InlinesSvgWithPrefixedIds) {
  const std::string svg =
      "<?xml version=\"1.0\"?>\n<!DOCTYPE svg>\n<svg xmlns=\"http://www.w3.org/2000/svg\">"
      "<defs><path id=\"g1\"/><clipPath id=\"c1\"/></defs><use xlink:href=\"#g1\"/>"
      "<g clip-path=\"url(#c1)\"/></svg>\n";
  EXPECT_EQ(inline_svg(svg, "f0-"),
            "<svg xmlns=\"http://www.w3.org/2000/svg\"><defs><path id=\"f0-g1\"/>"
            "<clipPath id=\"f0-c1\"/></defs><use xlink:href=\"#f0-g1\"/>"
            "<g clip-path=\"url(#f0-c1)\"/></svg>");
}

TEST(HtmlReport, RunRecordsRoundTrip) {
  efference::testing::TempDir t("efference-report", "record");
  const std::string job = job_record_text("abc123", 7, "[run]\nreps = 2\n");
  std::ofstream(t.path / kJobFile) << job;
  append_stage_times(t.path / kStagesFile, {{"generate", "ds1", 12.34}});
  append_stage_times(t.path / kStagesFile, {{"train", "training steps (2 runs)", 100}});
  append_stage_times(t.path / stages_file_name(0, 1, true), {{"analyse", "statistics", 0.5}});
  EXPECT_EQ(stages_file_name(0, 1, true), "stages-runs-0-1.csv");
  const JobRecord r = read_job_record(t.path);
  EXPECT_TRUE(r.has_job);
  EXPECT_TRUE(r.has_stages);
  EXPECT_EQ(r.config_hash, "abc123");
  EXPECT_EQ(r.seed, "7");
  EXPECT_FALSE(r.version.empty());
  EXPECT_FALSE(r.libraries.empty());
  ASSERT_EQ(r.stages.size(), 3u);  // stages-runs-0-1.csv sorts before stages.csv
  EXPECT_EQ(r.stages[0].stage, "analyse");
  EXPECT_EQ(r.stages[1].what, "ds1");
  EXPECT_NEAR(r.stages[1].seconds, 12.3, 1e-9);
  std::ofstream(t.path / "stages-bad.csv") << "stage,what,seconds\ntrain,x\n";
  EXPECT_THROW(read_job_record(t.path), std::exception);
  const JobRecord none = read_job_record(t.path / "missing");
  EXPECT_FALSE(none.has_job);
  EXPECT_FALSE(none.has_stages);
}

Findings two_findings() {
  Findings f;
  f.paper_name = "paper.toml";
  f.paper_hash = "h";
  f.inputs = {"exp1/metrics.csv"};
  Finding a;
  a.test = "exp 1 markers";
  a.item = "MIW vs WS0 <b>";
  a.verdict = Verdict::Holds;
  Finding b = a;
  b.verdict = Verdict::DoesNotHold;
  f.rows = {a, b};
  return f;
}

TEST(HtmlReport, PageHasRowsPerVerdictFiguresAndRecords) {
  const Findings f = two_findings();
  ReportPage page;
  page.findings = &f;
  page.figures_note = "figures not drawn (--no-figures)";
  ReportJob job;
  job.folder = "exp1";
  job.experiments = {{"1", {0, 1, 2, 4}, 1, 8}};
  page.jobs = {job};
  const std::string html = report_html(page);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>\n", 0), 0u);
  EXPECT_NE(html.find("<tr class=\"holds\">"), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"does-not-hold\">"), std::string::npos);
  EXPECT_NE(html.find("MIW vs WS0 &lt;b&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  EXPECT_NE(html.find("No figures in this report: figures not drawn (--no-figures)."),
            std::string::npos);
  EXPECT_NE(html.find("exp 1: 4 runs (0-2, 4), 1 phase of 8 epochs"), std::string::npos);
  EXPECT_NE(html.find("<dt>seed</dt><dd class=\"absent\">not recorded</dd>"), std::string::npos);
  EXPECT_NE(html.find("Time of its stages: <span class=\"absent\">not recorded</span>"),
            std::string::npos);
  EXPECT_EQ(report_html(page), html);  // no time or place in it

  page.figures = {{"figures/fig3.svg", "<svg width=\"10\" height=\"5\"><g id=\"a\"/></svg>"}};
  const std::string with = report_html(page);
  EXPECT_EQ(with.find("No figures"), std::string::npos);
  EXPECT_NE(with.find("<figure>\n<svg width=\"10\" height=\"5\"><g id=\"f0-a\"/></svg>\n"
                      "<figcaption>figures/fig3.svg</figcaption>"),
            std::string::npos);
}

}  // namespace
}  // namespace efference::report
