#pragma once
// A model's learned weights frame by frame on a test set, beside the arm's share of the frame
// (the renderer's truth): what `efference sequence` writes as frames.csv and compare reads
// back for the Figs. 5/6 finding. One home for that file's columns.
//   experiment,run,sample,episode,arm_share,arm_moving,miw_visual,miw_proprio,miw_motor
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace efference::report {

struct FrameValues {
  std::int64_t sample = 0;  // in the dataset file
  int episode = 0;
  // Share of the input's 32x32 cells (frame i) that differ from the stored background, the
  // renderer's scene without arm and balls: on DS1, where the arm is in view.
  double arm_share = 0;
  double arm_moving = 0;        // share of the cells the arm moved in (/samples/source 1)
  std::array<double, 3> miw{};  // visual, proprioceptive, motor
};

// The frames of one run (a checkpoint's experiment and run).
struct FrameRun {
  int experiment = 0, run = 0;
  std::vector<FrameValues> frames;
};

inline constexpr const char* kFramesHeader =
    "experiment,run,sample,episode,arm_share,arm_moving,miw_visual,miw_proprio,miw_motor";

std::string format_frames_csv(const std::vector<FrameRun>& runs);
// Throws InputError naming the file, line and field (header, field count, number).
std::vector<FrameRun> parse_frames_csv(std::string_view text, const std::string& name);
std::vector<FrameRun> read_frames_csv(const std::filesystem::path& path);

}  // namespace efference::report
