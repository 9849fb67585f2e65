#pragma once
// The paper's Figs. 5 and 6: a test sequence in which the hand enters the camera's view and
// one in which it leaves, picked by the renderer's truth (the input's cells that differ from
// the stored background, the scene rendered without arm and balls), shown in five rows per frame:
// the observed image v(t+1), the observed flow, the learned MIW, the predicted flow, the attenuated
// image. `efference sequence`.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "nn/model.hpp"

#include "report/sequence_frames.hpp"

namespace efference::report {

enum class Crossing { Enter, Leave };
const char* to_string(Crossing c);  // "enter", "leave"

// How clearly a window of arm shares shows the hand entering: the rise from its first frame
// to its last, less twice the first share (the hand starts out of view) and less every fall
// on the way. Leaving is entering played backwards.
double crossing_score(std::span<const double> share, Crossing c);

struct Window {
  std::int64_t first = -1;  // index in the test part; -1: no window scores above 0
  int frames = 0;
  double score = 0;
};
// A clear window of n consecutive samples within one episode, over the whole test part: of
// those scoring at least 0.8 of the best score, the one whose change sits nearest its middle,
// then the higher score, then the earliest. first -1 when no window scores above 0.
Window pick_window(std::span<const double> share, std::span<const std::int32_t> episode, int n,
                   Crossing c);

struct SequenceOptions {
  int frames = 8;
  std::vector<Crossing> kinds = {Crossing::Enter, Crossing::Leave};
  std::string scaling = "limits";  // the inputs' scaling, as the job trained (train.scaling)
  float threshold = nn::kReferenceMaskThreshold;  // the mask's, as the job's detect.threshold
  bool figures = true;
  std::string python = "/usr/bin/python3";
  std::filesystem::path figures_script;  // empty: analysis/figures.py of this source tree
};

struct SequenceOutcome {
  FrameRun frames;  // every frame of the test part
  std::vector<std::pair<Crossing, Window>> windows;
  std::vector<std::filesystem::path> written;
  std::string figures_note;  // why no figure was drawn, if none was
};

// Predicts every test frame of DATA with the checkpoint's model and its learned weights,
// picks a window per kind and writes into OUT (created; its files of these names replaced):
// frames.csv (sequence_frames.hpp), <kind>.csv (the window's frames: arm shares, weights,
// mean observed and predicted flow, mask share) and <kind>.{pdf,svg,png}. Throws InputError
// naming the file for a bad checkpoint or dataset, or when no window shows the crossing.
SequenceOutcome write_sequences(const std::filesystem::path& checkpoint,
                                const std::filesystem::path& data, const std::filesystem::path& out,
                                const SequenceOptions& opt);

}  // namespace efference::report
