// Figs. 5/6: the window score and pick on arm shares of known shape, frames.csv read back and
// refused where malformed, `write_sequences` end to end on a small generated DS1 with an
// initialised model's checkpoint, and compare drawing them for the run of exp. 1 at hand.
#pragma GCC diagnostic ignored \
    "-Wrestrict"  // GCC 12 false positive in string operator+ (bug 105329)
#include "report/sequence.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/scratch.hpp"
#include "config/config.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "generate/pipeline.hpp"
#include "report/compare.hpp"
#include "train/checkpoint.hpp"
#include "train/trainer.hpp"

namespace efference::report {
namespace {

namespace fs = std::filesystem;

TEST(Sequence, ScoresACleanEntranceAboveANoisyOne) {
  const std::vector<double> clean = {0, 0.02, 0.05, 0.1, 0.15};
  const std::vector<double> noisy = {0, 0.1, 0.02, 0.12, 0.15};
  const std::vector<double> late = {0.05, 0.06, 0.08, 0.1, 0.15};
  EXPECT_NEAR(crossing_score(clean, Crossing::Enter), 0.15, 1e-12);
  EXPECT_LT(crossing_score(noisy, Crossing::Enter), crossing_score(clean, Crossing::Enter));
  EXPECT_LT(crossing_score(late, Crossing::Enter), crossing_score(clean, Crossing::Enter));
  EXPECT_LT(crossing_score(clean, Crossing::Leave), 0);
  const std::vector<double> leaving(clean.rbegin(), clean.rend());
  EXPECT_NEAR(crossing_score(leaving, Crossing::Leave), 0.15, 1e-12);
}

TEST(Sequence, PicksTheBestWindowWithinOneEpisode) {
  // A weak entrance first, a clear one later, and a rise across an episode boundary.
  const std::vector<double> share = {0, 0.01, 0.02, 0.1, 0.3, 0, 0.1, 0.2, 0.3, 0, 0.5};
  const std::vector<std::int32_t> episode = {0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 2};
  const Window w = pick_window(share, episode, 4, Crossing::Enter);
  EXPECT_EQ(w.first, 5);
  EXPECT_NEAR(w.score, 0.3, 1e-12);
  EXPECT_EQ(pick_window(share, episode, 4, Crossing::Leave).first, -1);  // the arm never leaves
  // Of a jump seen from windows shifted along, the one with the jump in its middle.
  const std::vector<double> jump = {0, 0, 0, 0, 0.3, 0.3, 0.3, 0.3};
  EXPECT_EQ(pick_window(jump, std::vector<std::int32_t>(8, 0), 4, Crossing::Enter).first, 2);
  const std::vector<double> drop(jump.rbegin(), jump.rend());
  EXPECT_EQ(pick_window(drop, std::vector<std::int32_t>(8, 0), 4, Crossing::Leave).first, 2);
  const std::vector<double> flat(6, 0.2);
  EXPECT_EQ(pick_window(flat, std::vector<std::int32_t>(6, 0), 3, Crossing::Enter).first, -1);
}

TEST(Sequence, FramesCsvRoundTripAndErrors) {
  const std::vector<FrameRun> runs = {
      {1, 0, {{10, 3, 0.25, 0.1, {0.2, 0.3, 0.5}}, {11, 3, 0, 0, {0.1, 0.4, 0.5}}}},
      {1, 1, {{10, 3, 0.25, 0.1, {0.3, 0.3, 0.4}}}}};
  const std::string text = format_frames_csv(runs);
  EXPECT_EQ(text.substr(0, text.find('\n')), kFramesHeader);
  const std::vector<FrameRun> back = parse_frames_csv(text, "f.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].frames.size(), 2u);
  EXPECT_EQ(back[0].frames[1].sample, 11);
  EXPECT_DOUBLE_EQ(back[1].frames[0].miw[2], 0.4);
  try {
    parse_frames_csv(std::string(kFramesHeader) + "\n1,0,10,3,x,0,0.2,0.3,0.5\n", "f.csv");
    ADD_FAILURE() << "a bad number was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("f.csv:2: field 'arm_share'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(parse_frames_csv("sample,arm\n", "f.csv"), InputError);
  EXPECT_THROW(parse_frames_csv(std::string(kFramesHeader) + "\n1,0,10\n", "f.csv"), InputError);
}

// A DS1 of 2,000 samples in episodes of 1,000: its test part is the last 100 samples, in
// which the hand enters the view and leaves it. Generated once per test binary.
struct SmallDs1 {
  efference::testing::TempDir dir{"efference-report", "ds1"};
  fs::path file = dir.path / "ds1.h5";
  SmallDs1() {
    const std::string text =
        "[dataset]\nsamples = 2000\nepisode_samples = 1000\nseed = 3\n[world]\nscenario = "
        "\"DS1\"\n";
    generate::RunOptions o;
    o.threads = 2;
    o.quiet = true;
    generate::generate_dataset(generate::load_scenario(config::Config::parse(text, "small.toml")),
                               file, o);
  }
};

const fs::path& small_ds1() {
  static const SmallDs1 d;
  return d.file;
}

// An initialised model's checkpoint as run 2 of exp. 1.
void write_model(const fs::path& path, int run) {
  nn::Model m(nn::ModelOptions::as_coded(), 7);
  train::Checkpoint c;
  c.layout_hash = train::layout_hash(m);
  c.experiment = 1;
  c.run = run;
  c.params.assign(m.params().begin(), m.params().end());
  c.m.assign(c.params.size(), 0.f);
  c.v.assign(c.params.size(), 0.f);
  fs::create_directories(path.parent_path());
  train::write_checkpoint(path, c);
}

TEST(Sequence, WritesFramesAndWindowsOfARun) {
  efference::testing::TempDir t("efference-report", "sequence");
  const fs::path ckpt = t.path / "checkpoint.bin";
  write_model(ckpt, 2);
  SequenceOptions o;
  o.frames = 4;
  o.figures = false;
  const SequenceOutcome r = write_sequences(ckpt, small_ds1(), t.path / "out", o);
  ASSERT_EQ(r.frames.frames.size(), 100u);
  EXPECT_EQ(r.frames.run, 2);
  EXPECT_EQ(r.frames.frames.front().sample, 1900);
  const std::vector<FrameRun> back = read_frames_csv(t.path / "out" / "frames.csv");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].frames.size(), 100u);
  ASSERT_EQ(r.windows.size(), 2u);
  for (const auto& [kind, w] : r.windows) {
    EXPECT_GT(w.score, 0);
    const std::string csv = read_file(t.path / "out" / (std::string(to_string(kind)) + ".csv"));
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5) << csv;  // header and 4 frames
    EXPECT_FALSE(fs::exists(t.path / "out" / (std::string(to_string(kind)) + "-arrays")));
  }
  EXPECT_THROW(write_sequences(small_ds1(), small_ds1(), t.path / "bad", o), InputError);
}

bool have_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib, numpy' 2>/dev/null") == 0;
}

// A reproduction as `efference run` leaves it: DIR/exp1/metrics.csv, the run's checkpoint in
// DIR/exp1/exp1/run00/ and DS1 in DIR/data/. compare draws Figs. 5 and 6 into OUT/sequence/
// and the Figs. 5/6 finding has data; without the checkpoint it reads DIR/sequence/frames.csv.
TEST(Sequence, CompareDrawsTheRunOfExp1AtHand) {
  efference::testing::TempDir t("efference-report", "seqcmp");
  const fs::path dir = t.path / "repro";
  fs::create_directories(dir / "exp1");
  fs::create_directories(dir / "data");
  std::string metrics = metrics::header() + "\n";
  for (int r = 0; r < 3; ++r)
    for (const char* c : {"raw", "MIW", "WS0", "WS1", "WS2", "WS3", "WS4", "WS5"})
      metrics += "1,0," + std::to_string(r) + ",0," + c + ",markers," +
                 std::to_string(7 + 0.1 * r + (c[0] == 'r' ? 0 : 0.5)) + "\n";
  write_file_atomic(dir / "exp1" / "metrics.csv", metrics);
  write_model(dir / "exp1" / "exp1" / "run00" / "checkpoint.bin", 0);
  fs::copy_file(small_ds1(), dir / "data" / "ds1-0123456789abcdef.h5");
  const fs::path paper = fs::path(EFFERENCE_SOURCE_DIR) / "analysis" / "paper.toml";
  CompareOptions o;
  o.figures = have_matplotlib();
  const CompareOutcome r = compare_reproduction(dir, paper, t.path / "out", o);
  EXPECT_TRUE(fs::exists(t.path / "out" / "sequence" / "frames.csv"));
  EXPECT_EQ(fs::exists(t.path / "out" / "sequence" / "enter.png"), o.figures);
  EXPECT_FALSE(fs::exists(t.path / "out" / "sequence" / "enter-arrays"));
  const Finding& f = r.findings.rows.back();
  ASSERT_EQ(f.test, "Figs. 5/6");
  EXPECT_NE(f.verdict, Verdict::NoData) << f.note;
  EXPECT_EQ(f.note, "from sequence/frames.csv of exp1/exp1/run00/checkpoint.bin");
  // Kept frames, no checkpoint: the row reads them.
  fs::remove_all(dir / "exp1" / "exp1");
  fs::create_directories(dir / "sequence");
  fs::copy_file(t.path / "out" / "sequence" / "frames.csv", dir / "sequence" / "frames.csv");
  o.figures = false;
  const CompareOutcome k = compare_reproduction(dir, paper, t.path / "out2", o);
  EXPECT_EQ(k.findings.rows.back().ours, f.ours);
  EXPECT_EQ(k.findings.rows.back().note, "from sequence/frames.csv");
  EXPECT_FALSE(fs::exists(t.path / "out2" / "sequence"));
}

}  // namespace
}  // namespace efference::report
