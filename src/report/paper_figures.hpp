#pragma once
// The paper's figures 3, 4 and 7-10 from tidy metrics files, drawn by analysis/figures.py
// with matplotlib (vector PDF and SVG, and PNG): means over runs with SD bands, all
// conditions of an experiment in one panel, the phases of exps 4-5 marked.
#include <filesystem>
#include <string>
#include <vector>

namespace efference::report {

struct FigureRun {
  std::vector<std::string> files;  // written, relative to the output directory, sorted
  std::string note;                // why nothing was drawn (no python, no matplotlib)
};

// Runs `python script --out DIR METRICS...`. A missing interpreter or matplotlib is not an
// error: nothing is drawn and `note` says what to install. Any other failure of the script
// throws ToolError (exit 69). A stop signal (stop.hpp) stops the script too and throws
// Interrupted; the script never outlives this process. An empty `script` means analysis/figures.py
// of this source tree.
FigureRun draw_paper_figures(const std::vector<std::filesystem::path>& metrics,
                             const std::filesystem::path& dir, const std::string& python,
                             const std::filesystem::path& script = {});

// Runs `python script --out DIR ARGS...` as draw_paper_figures does (the same notes and
// errors); `files` lists what DIR holds afterwards.
FigureRun run_figure_script(const std::vector<std::string>& args, const std::filesystem::path& dir,
                            const std::string& python, const std::filesystem::path& script = {});

}  // namespace efference::report
