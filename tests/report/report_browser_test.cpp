// OUT/report.html of `efference compare` opened in a real headless browser (Debian's
// chromium): the findings table has its rows, every figure renders with a nonzero size, the
// console shows nothing (the page has no script of its own: any message is an error, such
// as a resource it failed to load), and a screenshot is kept. Skipped without chromium.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/run_cli.hpp"
#include "common/scratch.hpp"
#include "synthetic_metrics.hpp"

namespace efference::report {
namespace {

namespace fs = std::filesystem;

// chromium on PATH, or empty.
std::string find_chromium() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (std::size_t pos = 0; pos <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', pos), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(pos, end - pos)) / "chromium";
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
    pos = end + 1;
  }
  return {};
}

// Runs chromium headless on `page` with `what` ("--dump-dom" or "--screenshot=FILE"); its
// stdout and stderr (where --enable-logging puts the page's console) land in `out`, `err`.
int run_chromium(const std::string& chromium, const fs::path& page, const std::string& what,
                 const fs::path& out, const fs::path& err) {
  const std::string cmd = chromium +
                          " --headless --no-sandbox --disable-gpu --no-first-run"
                          " --enable-logging=stderr --v=0 --window-size=1280,2400 " +
                          what + " file://" + page.string() + " > " + out.string() + " 2> " +
                          err.string();
  return std::system(cmd.c_str());
}

// The report with a probe at the end of its body: the count of findings rows, of figures and
// of figures laid out with a nonzero width and height, written into the page's title.
constexpr const char* kProbe = R"(<script>
const figures = [...document.querySelectorAll('figure > svg')];
const shown = figures.filter(s => { const r = s.getBoundingClientRect(); return r.width > 0 && r.height > 0; });
document.title = 'probe rows=' + document.querySelectorAll('table.findings tbody tr').length +
    ' figures=' + figures.length + ' shown=' + shown.length;
</script>
)";

void write_probe(const fs::path& report, const fs::path& probe, const std::string& script) {
  std::string html = testing::slurp(report);
  const std::size_t end = html.rfind("</body>");
  ASSERT_NE(end, std::string::npos);
  html.insert(end, script);
  std::ofstream(probe, std::ios::binary) << html;
}

// Lines of chromium's stderr that come from the page's console.
std::string console_lines(const std::string& err) {
  std::string lines;
  for (std::size_t pos = 0; pos < err.size();) {
    const std::size_t end = std::min(err.find('\n', pos), err.size());
    const std::string line = err.substr(pos, end - pos);
    if (line.find(":CONSOLE") != std::string::npos) lines += line + "\n";
    pos = end + 1;
  }
  return lines;
}

TEST(ReportBrowser, TableFiguresAndConsole) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh)";
  efference::testing::TempDir t("efference-report", "browser");
  testing::write_synthetic_reproduction(t.path / "repro");
  const std::string paper = std::string(EFFERENCE_SOURCE_DIR) + "/analysis/paper.toml";
  const fs::path out = t.path / "out";
  const auto r = testing::run_cli(
      "compare " + (t.path / "repro").string() + " --paper " + paper + " --out " + out.string(),
      t.path);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = testing::slurp(out / "report.html");
  // Self-contained: nothing in it is fetched.
  EXPECT_EQ(html.find(" src="), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  const std::string csv = testing::slurp(out / "findings.csv");
  const long rows = std::count(csv.begin(), csv.end(), '\n') - 1;  // less the header
  long figures = 0;
  for (const auto& e : fs::directory_iterator(out / "figures"))
    figures += e.path().extension() == ".svg";
  ASSERT_GT(figures, 0) << "compare drew no SVG figures: " << r.err;

  const fs::path probe = t.path / "probe.html", dom = t.path / "dom.html", err = t.path / "err.txt";
  write_probe(out / "report.html", probe, kProbe);
  ASSERT_EQ(run_chromium(chromium, probe, "--dump-dom", dom, err), 0) << testing::slurp(err);
  const std::string expect = "<title>probe rows=" + std::to_string(rows) +
                             " figures=" + std::to_string(figures) +
                             " shown=" + std::to_string(figures) + "</title>";
  EXPECT_NE(testing::slurp(dom).find(expect), std::string::npos)
      << "expected " << expect << " in\n"
      << testing::slurp(dom).substr(0, 600);
  EXPECT_EQ(console_lines(testing::slurp(err)), "");

  // The console check sees an error where there is one.
  const fs::path bad = t.path / "bad.html";
  write_probe(out / "report.html", bad, "<script>console.error('probe error');</script>\n");
  run_chromium(chromium, bad, "--dump-dom", dom, err);
  EXPECT_NE(console_lines(testing::slurp(err)).find("probe error"), std::string::npos)
      << testing::slurp(err);

  // The screenshot outlives the scratch directory.
  const fs::path keep = fs::temp_directory_path() / "efference-report-browser";
  fs::create_directories(keep);
  const fs::path shot = keep / "report.png";
  fs::remove(shot);
  ASSERT_EQ(run_chromium(chromium, out / "report.html", "--screenshot=" + shot.string(), dom, err),
            0)
      << testing::slurp(err);
  ASSERT_TRUE(fs::is_regular_file(shot)) << testing::slurp(err);
  EXPECT_GT(fs::file_size(shot), 10000u);
  fs::copy_file(out / "report.html", keep / "report.html", fs::copy_options::overwrite_existing);
  std::printf("screenshot of the report: %s (the page: %s)\n", shot.c_str(),
              (keep / "report.html").c_str());
}

}  // namespace
}  // namespace efference::report
