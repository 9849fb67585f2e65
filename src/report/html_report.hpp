#pragma once
// OUT/report.html of `efference compare`: one self-contained page (inline CSS and SVG, no
// script, nothing fetched) with the findings tally, the paper's figures as drawn into
// OUT/figures/ and OUT/sequence/, the findings table coloured by verdict, and for each job
// folder of the reproduction what its run recorded: seed, config hash, revision, libraries,
// runs and the time of its stages. The same inputs give the same bytes (no time or place).
#include <filesystem>
#include <string>
#include <vector>

#include "report/findings.hpp"
#include "report/run_record.hpp"

namespace efference::report {

inline constexpr const char* kReportFile = "report.html";

// A figure to inline: its file name (as the caption) and its SVG text.
struct ReportFigure {
  std::string name, svg;
};

// The runs of one experiment in a metrics file.
struct ReportRuns {
  std::string experiment;
  std::vector<int> runs;
  int phases = 0, epochs = 0;  // the most a run of it has (epochs of one phase)
};

// One job folder of the reproduction: the folder of a metrics file, relative to DIR.
struct ReportJob {
  std::string folder;
  JobRecord record;
  std::vector<ReportRuns> experiments;
};

struct ReportPage {
  const Findings* findings = nullptr;
  std::vector<ReportFigure> figures;
  std::string figures_note;  // why there are no figures, shown when `figures` is empty
  std::vector<ReportJob> jobs;
};

// The job folders of `metrics` (files under `dir`), each with its record and its runs.
std::vector<ReportJob> report_jobs(const std::filesystem::path& dir,
                                   const std::vector<std::filesystem::path>& metrics);
// Every *.svg of each of `dirs`, in name order with numbers as numbers (fig3 before fig10;
// dirs in the order given); missing dirs are skipped.
std::vector<ReportFigure> read_figures(const std::vector<std::filesystem::path>& dirs);

// `s` with &, <, >, " and ' as character references.
std::string html_escape(const std::string& s);
// An SVG file's text as an element to inline: from its <svg> tag on (no XML declaration or
// doctype), every id and reference to one prefixed with `prefix` so that figures drawn with
// the same glyph and clip ids do not collide in one page.
std::string inline_svg(const std::string& svg, const std::string& prefix);

std::string report_html(const ReportPage& page);

}  // namespace efference::report
