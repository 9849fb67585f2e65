// analysis/figures.py through draw_paper_figures: the paper's figures for the experiments
// present, in three formats, the same bytes on a re-run; a missing matplotlib or
// interpreter is a note, a failing script an error.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "common/scratch.hpp"
#include "core/error.hpp"
#include "report/paper_figures.hpp"
#include "synthetic_metrics.hpp"

namespace efference::report {
namespace {

namespace fs = std::filesystem;

bool have_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib, numpy' 2>/dev/null") == 0;
}

TEST(PaperFigures, ThePapersFiguresForTheExperimentsPresent) {
  if (!have_matplotlib()) GTEST_SKIP() << "python3-matplotlib is not installed";
  efference::testing::TempDir t("efference-report", "pyfig");
  std::ofstream(t.path / "metrics.csv") << testing::synthetic_metrics();
  const FigureRun a =
      draw_paper_figures({t.path / "metrics.csv"}, t.path / "a", "/usr/bin/python3");
  EXPECT_EQ(a.note, "");
  // Synthetic losses exist for exps 1-3 and 6 only, markers for 1, 4 and 6: no Fig. 7.
  std::vector<std::string> want;
  for (const char* f : {"fig10_markers_exps6-7", "fig3_loss_exps1-3", "fig4_markers_exps1-3",
                        "fig8_markers_exps4-5", "fig9_loss_exps6-7"})
    for (const char* ext : {".pdf", ".png", ".svg"}) want.push_back(std::string(f) + ext);
  EXPECT_EQ(a.files, want);
  for (const auto& f : a.files) {
    const std::string bytes = testing::slurp(t.path / "a" / f);
    std::string magic = "<svg";
    if (f.ends_with(".png")) magic = "\x89PNG";
    if (f.ends_with(".pdf")) magic = "%PDF";
    // PNG and PDF open with their signature; SVG after an XML header.
    EXPECT_EQ(f.ends_with(".svg") ? bytes.find(magic) != std::string::npos : bytes.find(magic) == 0,
              true)
        << f;
    EXPECT_GT(bytes.size(), 5000u) << f;
  }
  // The phases of exp. 4 are marked in its panel.
  EXPECT_NE(testing::slurp(t.path / "a" / "fig8_markers_exps4-5.svg").find("Ph. 1"),
            std::string::npos);
  const FigureRun b =
      draw_paper_figures({t.path / "metrics.csv"}, t.path / "b", "/usr/bin/python3");
  ASSERT_EQ(b.files, a.files);
  for (const auto& f : a.files)
    EXPECT_EQ(testing::slurp(t.path / "a" / f), testing::slurp(t.path / "b" / f)) << f;
}

TEST(PaperFigures, NoMatplotlibOrNoPythonIsANoteAndAFailingScriptAnError) {
  efference::testing::TempDir t("efference-report", "pyfig-missing");
  std::ofstream(t.path / "metrics.csv") << testing::synthetic_metrics();
  // Debian's python without its site packages: matplotlib cannot be imported.
  const fs::path bare = t.path / "bare-python";
  std::ofstream(bare) << "#!/bin/sh\nexec /usr/bin/python3 -S \"$@\"\n";
  fs::permissions(bare, fs::perms::owner_all);
  const FigureRun r = draw_paper_figures({t.path / "metrics.csv"}, t.path / "f", bare.string());
  EXPECT_TRUE(r.files.empty());
  EXPECT_NE(r.note.find("matplotlib is not available"), std::string::npos) << r.note;
  EXPECT_FALSE(fs::exists(t.path / "f"));
  const FigureRun n =
      draw_paper_figures({t.path / "metrics.csv"}, t.path / "f", "/nonexistent/python3");
  EXPECT_NE(n.note.find("cannot run /nonexistent/python3"), std::string::npos) << n.note;
  if (!have_matplotlib()) return;
  EXPECT_THROW(draw_paper_figures({t.path / "missing.csv"}, t.path / "f", "/usr/bin/python3"),
               Error);
}

}  // namespace
}  // namespace efference::report
