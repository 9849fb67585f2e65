// report.html: the findings, the figures and the runs' records in one page. The page has no
// script and fetches nothing: CSS and SVG are inline, so it opens offline from any folder.
// GCC 12 reports a false -Wrestrict in std::string operator+ at -O3 (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"
#include "report/html_report.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "core/atomic_file.hpp"
#include "metrics/metrics.hpp"
#include "report/compare.hpp"

namespace efference::report {
namespace {

constexpr const char* kStyle =
    R"(body{font:15px/1.45 system-ui,sans-serif;margin:2em auto;max-width:75em;padding:0 1em;color:#1b1b1b}
h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.8em 0}th,td{border:1px solid #ccc;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f0f0f0}td.n{text-align:right}
.holds{background:#dcf3dc}.reversed{background:#f8d4d4}.does-not-hold{background:#fbe6c8}
.ceiling{background:#dde6f6}.no-data{background:#ececec;color:#555}
table.findings td{font-size:.9em}table.findings td.v{font-weight:600;white-space:nowrap}
figure{margin:1.5em 0}figure svg{max-width:100%;height:auto;display:block}
figcaption{color:#555;font-size:.9em}.absent{color:#8a4b00;font-style:italic}
dl{display:grid;grid-template-columns:max-content auto;gap:.2em 1em}dt{font-weight:600}dd{margin:0}
)";

// "does not hold" -> "does-not-hold": the row's CSS class.
std::string verdict_class(Verdict v) {
  std::string c = to_string(v);
  std::replace(c.begin(), c.end(), ' ', '-');
  return c;
}

std::string cell(const std::string& text, const std::string& cls = "") {
  const std::string attr = cls.empty() ? "" : " class=\"" + cls + "\"";
  return "<td" + attr + ">" + html_escape(text) + "</td>";
}

std::string header_row(const std::vector<std::string>& names) {
  std::string h = "<tr>";
  for (const std::string& n : names) h += "<th>" + html_escape(n) + "</th>";
  return h + "</tr>\n";
}

std::string tally_section(const Findings& f) {
  const Tally t = tally(f);
  std::vector<std::string> head = {"kind", "total"};
  for (const Verdict v : kVerdicts) head.emplace_back(to_string(v));
  std::string h = "<p class=\"tally\"><strong>" + html_escape(tally_line(t)) + "</strong></p>\n";
  h += "<table class=\"tally\">\n" + header_row(head);
  for (std::size_t k = 0; k < std::size(kFindingKinds); ++k) {
    int total = 0;
    for (const int n : t.by_kind[k]) total += n;
    h += "<tr>" + cell(to_string(kFindingKinds[k])) + cell(std::to_string(total), "n");
    for (std::size_t v = 0; v < std::size(kVerdicts); ++v)
      h += cell(std::to_string(t.by_kind[k][v]),
                t.by_kind[k][v] ? verdict_class(kVerdicts[v]) : "n");
    h += "</tr>\n";
  }
  return h + "</table>\n";
}

std::string findings_table(const Findings& f) {
  std::string h = "<h2 id=\"claims\">Findings by claim</h2>\n";
  h += "<table class=\"findings\">\n<thead>" +
       header_row(
           {"kind", "where", "test", "item", "paper", "ours", "direction", "verdict", "note"}) +
       "</thead>\n<tbody>\n";
  for (const Finding& r : f.rows) {
    const std::string v = verdict_class(r.verdict);
    h += "<tr class=\"" + v + "\">" + cell(to_string(r.kind)) + cell(r.where) + cell(r.test) +
         cell(r.item) + cell(r.paper) + cell(r.ours) + cell(r.direction) +
         cell(to_string(r.verdict), "v") + cell(r.note) + "</tr>\n";
  }
  return h + "</tbody>\n</table>\n";
}

std::string figures_section(const ReportPage& page) {
  std::string h = "<h2 id=\"figures\">Figures</h2>\n";
  if (page.figures.empty())
    return h + "<p class=\"absent\">No figures in this report: " + html_escape(page.figures_note) +
           ".</p>\n";
  for (std::size_t i = 0; i < page.figures.size(); ++i) {
    const ReportFigure& f = page.figures[i];
    h += "<figure>\n" + inline_svg(f.svg, "f" + std::to_string(i) + "-") + "\n<figcaption>" +
         html_escape(f.name) + "</figcaption>\n</figure>\n";
  }
  return h;
}

// "1 run", "2 runs".
std::string count(std::size_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

std::string runs_text(const ReportRuns& r) {
  std::string ids;
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    // Consecutive run numbers as one range: "0-9", "0-3, 5".
    std::size_t j = i;
    while (j + 1 < r.runs.size() && r.runs[j + 1] == r.runs[j] + 1) ++j;
    ids += (ids.empty() ? "" : ", ") + std::to_string(r.runs[i]) +
           (j > i ? "-" + std::to_string(r.runs[j]) : "");
    i = j;
  }
  return "exp " + r.experiment + ": " + count(r.runs.size(), "run") + " (" + ids + "), " +
         count(static_cast<std::size_t>(r.phases), "phase") + " of " +
         count(static_cast<std::size_t>(r.epochs), "epoch");
}

std::string field(const std::string& name, const std::string& value) {
  const bool have = !value.empty();
  return "<dt>" + html_escape(name) + "</dt><dd" + (have ? "" : " class=\"absent\"") + ">" +
         html_escape(have ? value : "not recorded") + "</dd>\n";
}

std::string stages_table(const JobRecord& r) {
  if (!r.has_stages)
    return "<p>Time of its stages: <span class=\"absent\">not recorded</span> (no " +
           std::string(kStagesFile) + ").</p>\n";
  // Summed over the calls that ran each stage (a resumed job adds a call).
  std::vector<std::pair<std::string, double>> sums;
  std::map<std::string, int> calls;
  for (const StageTime& s : r.stages) {
    const std::string key = s.stage + ": " + s.what;
    auto it = std::find_if(sums.begin(), sums.end(), [&](const auto& p) { return p.first == key; });
    if (it == sums.end()) it = sums.insert(sums.end(), {key, 0.0});
    it->second += s.seconds;
    ++calls[key];
  }
  std::string h = "<table class=\"stages\">\n" + header_row({"stage", "wall seconds", "calls"});
  for (const auto& [key, seconds] : sums) {
    char num[32];
    std::snprintf(num, sizeof num, "%.1f", seconds);
    h += "<tr>" + cell(key) + cell(num, "n") + cell(std::to_string(calls[key]), "n") + "</tr>\n";
  }
  return h + "</table>\n";
}

std::string job_section(const ReportJob& j) {
  const JobRecord& r = j.record;
  std::string h = "<h3>" + html_escape(j.folder) + "</h3>\n<dl>\n";
  h += field("seed", r.seed) + field("config hash", r.config_hash) + field("revision", r.version) +
       field("libraries", r.libraries);
  std::string runs;
  for (const ReportRuns& e : j.experiments) runs += (runs.empty() ? "" : "; ") + runs_text(e);
  h += field("runs", runs) + "</dl>\n";
  if (!r.has_job)
    h += "<p class=\"absent\">The folder holds no " + std::string(kJobFile) +
         ": its seed, hash, revision and libraries are not recorded.</p>\n";
  return h + stages_table(r);
}

std::string experiments_section(const ReportPage& page) {
  std::string h = "<h2 id=\"experiments\">Experiments</h2>\n";
  for (const ReportJob& j : page.jobs) h += job_section(j);
  return h;
}

std::string head_section(const Findings& f) {
  std::string inputs;
  for (const std::string& i : f.inputs) inputs += (inputs.empty() ? "" : ", ") + i;
  return "<h1>The paper's findings in the reproduction</h1>\n<p>Against " +
         html_escape(f.paper_name) + " (config hash " + html_escape(f.paper_hash) + ") from " +
         html_escape(inputs) +
         ". <a href=\"#findings\">Findings</a> &middot; <a href=\"#figures\">Figures</a> "
         "&middot; <a href=\"#claims\">Findings by claim</a> &middot; <a "
         "href=\"#experiments\">Experiments</a></p>\n<h2 id=\"findings\">Findings</h2>\n";
}

// Replaces every `from` in `s` by `to`.
void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
}

}  // namespace

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string inline_svg(const std::string& svg, const std::string& prefix) {
  const std::size_t start = svg.find("<svg");
  std::string s = start == std::string::npos ? std::string() : svg.substr(start);
  replace_all(s, " id=\"", " id=\"" + prefix);
  replace_all(s, "href=\"#", "href=\"#" + prefix);
  replace_all(s, "url(#", "url(#" + prefix);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

std::vector<ReportJob> report_jobs(const std::filesystem::path& dir,
                                   const std::vector<std::filesystem::path>& metrics) {
  std::vector<ReportJob> jobs;
  for (const std::filesystem::path& m : metrics) {
    ReportJob j;
    const std::filesystem::path folder = m.parent_path();
    j.folder = folder.lexically_relative(dir).generic_string();
    if (j.folder.empty() || j.folder == ".") j.folder = dir.filename().generic_string();
    j.record = read_job_record(folder);
    std::map<std::string, std::set<int>> runs;
    std::map<std::string, std::pair<int, int>> sizes;  // phases, epochs
    for (const MetricRow& r : metrics::read_csv(m)) {
      runs[r.experiment].insert(r.run);
      auto& [phases, epochs] = sizes[r.experiment];
      phases = std::max(phases, r.phase + 1);
      epochs = std::max(epochs, r.epoch + 1);
    }
    for (const auto& [e, ids] : runs)
      j.experiments.push_back({e, {ids.begin(), ids.end()}, sizes[e].first, sizes[e].second});
    jobs.push_back(std::move(j));
  }
  return jobs;
}

std::vector<ReportFigure> read_figures(const std::vector<std::filesystem::path>& dirs) {
  namespace fs = std::filesystem;
  std::vector<ReportFigure> out;
  for (const fs::path& d : dirs) {
    std::vector<fs::path> svgs;
    std::error_code ec;
    for (fs::directory_iterator it(d, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
      if (it->path().extension() == ".svg") svgs.push_back(it->path());
    std::sort(svgs.begin(), svgs.end(), [](const fs::path& a, const fs::path& b) {
      return natural_less(a.filename().string(), b.filename().string());
    });
    for (const fs::path& p : svgs)
      out.push_back({(d.filename() / p.filename()).generic_string(), read_file(p)});
  }
  return out;
}

std::string report_html(const ReportPage& page) {
  const Findings& f = *page.findings;
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
         "<title>efference: the paper beside the reproduction</title>\n<style>\n" +
         std::string(kStyle) + "</style>\n</head>\n<body>\n" + head_section(f) + tally_section(f) +
         figures_section(page) + findings_table(f) + experiments_section(page) +
         "</body>\n</html>\n";
}

}  // namespace efference::report
