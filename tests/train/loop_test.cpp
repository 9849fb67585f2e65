// The training loop on a stand-in linear model: learning, partial batches, checkpoints and
// bitwise resume. (The same properties with nn::Model are in trainer_test.cpp.)
#include "train/loop.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "fake_model.hpp"
#include "run_helpers.hpp"
#include "train/checkpoint.hpp"
#include "train/loader.hpp"

namespace efference::train {
namespace {

namespace fs = std::filesystem;
using testing::learnable_set;
using testing::LinearFlowModel;

fs::path temp_dir(const std::string& name) { return testing::temp_dir("efference_train", name); }

using testing::value;

struct KillAt : std::runtime_error {
  KillAt() : std::runtime_error("killed") {}
};

TEST(Loop, LearnsALearnableFlowFarBelowTheMeanPredictor) {
  const TrainData data =
      TrainData::from_sets({learnable_set(570, 1)}, learnable_set(100, 2), Scaling::Limits);
  LinearFlowModel model(3);
  RunSpec spec;
  spec.seed = 11;
  spec.epochs = 6;
  spec.quiet = true;
  spec.adam.lr = 1e-2;  // the stand-in is linear and small; 108 steps at 1e-3 stay short
  const LoopResult r = run_loop(spec, data.view(), model);
  const double baseline = testing::mean_flow_loss(*data.view().phases[0], data.test());
  const double first = value(r.metrics, 0, 0, "val_loss");
  const double last = value(r.metrics, 0, 5, "val_loss");
  std::printf("mean-flow loss %.6g, val_loss epoch 1 %.6g, epoch 6 %.6g\n", baseline, first, last);
  for (int e = 1; e < 6; ++e)
    EXPECT_LT(value(r.metrics, 0, e, "val_loss"), value(r.metrics, 0, e - 1, "val_loss")) << e;
  EXPECT_LT(last, 0.2 * baseline);
  // 570 = 17 full batches + one of 26, kept: 18 steps per epoch.
  EXPECT_EQ(r.adam_steps, 6u * 18u);
  EXPECT_EQ(r.metrics.size(), 6u * 12u);  // the 12 rows of epoch_rows() per epoch
  EXPECT_DOUBLE_EQ(value(r.metrics, 0, 0, "miw_motor"), 0.5);
  EXPECT_DOUBLE_EQ(value(r.metrics, 0, 0, "val_aux_motor"), 3 * value(r.metrics, 0, 0, "val_main"));
}

TEST(Loop, KillAndResumeEndsBitwiseIdentical) {
  // Two phases on different data, two epochs each; the kill lands inside phase 1 epoch 0
  // (after phase 0's checkpoints), so the resume crosses a phase boundary.
  const TrainData data = TrainData::from_sets({learnable_set(100, 1), learnable_set(90, 5)},
                                              learnable_set(40, 2), Scaling::Limits);
  const auto dir = temp_dir("resume");
  RunSpec spec;
  spec.seed = 5;
  spec.epochs = 2;
  spec.quiet = true;
  spec.config_hash = "cafe";
  auto hook = [](LoopEpoch& e) {
    e.rows.push_back({"0", e.phase, 0, e.epoch, "MIW", "markers", e.metrics.val_loss * 2});
  };

  spec.out_dir = dir / "straight";
  LinearFlowModel a(3);
  const LoopResult ra = run_loop(spec, data.view(), a, hook);

  spec.out_dir = dir / "killed";
  LinearFlowModel b(3);
  EXPECT_THROW(run_loop(spec, data.view(), b,
                        [&](LoopEpoch& e) {
                          if (e.phase == 1) throw KillAt();
                          hook(e);
                        }),
               KillAt);
  spec.resume = true;
  LinearFlowModel c(99);  // other init: everything must come from the checkpoint
  const LoopResult rc = run_loop(spec, data.view(), c, hook);
  EXPECT_EQ(rc.epochs_trained, 2);
  EXPECT_EQ(rc.adam_steps, ra.adam_steps);

  ASSERT_EQ(a.params().size(), c.params().size());
  EXPECT_EQ(0, std::memcmp(a.params().data(), c.params().data(), a.params().size_bytes()));
  EXPECT_EQ(read_file(dir / "straight" / kMetricsFile), read_file(dir / "killed" / kMetricsFile));
  EXPECT_EQ(read_file(dir / "straight" / kCheckpointFile),
            read_file(dir / "killed" / kCheckpointFile));
  EXPECT_EQ(rc.metrics.size(), 4u * 13u);  // 12 trainer rows + 1 hook row per epoch

  // Resuming a finished run trains nothing and returns the same rows.
  LinearFlowModel d(3);
  const LoopResult rd = run_loop(spec, data.view(), d, hook);
  EXPECT_EQ(rd.epochs_trained, 0);
  EXPECT_EQ(rd.metrics.size(), rc.metrics.size());
  fs::remove_all(dir);
}

// Replay draws from (run seed, phase, epoch) alone: a run killed inside a replaying phase
// resumes to the same bytes, and the checkpoint holds nothing new.
TEST(Loop, ReplayKillAndResumeEndsBitwiseIdentical) {
  const TrainData data =
      TrainData::from_sets({learnable_set(100, 1), learnable_set(90, 5), learnable_set(80, 6)},
                           learnable_set(40, 2), Scaling::Limits);
  const auto dir = temp_dir("replay_resume");
  RunSpec spec;
  spec.seed = 5;
  spec.epochs = 2;
  spec.quiet = true;
  spec.config_hash = "cafe";
  spec.replay = 0.3;

  spec.out_dir = dir / "straight";
  LinearFlowModel a(3);
  const LoopResult ra = run_loop(spec, data.view(), a);

  spec.out_dir = dir / "killed";
  LinearFlowModel b(3);
  EXPECT_THROW(run_loop(spec, data.view(), b,
                        [](LoopEpoch& e) {
                          if (e.phase == 2 && e.epoch == 1) throw KillAt();
                        }),
               KillAt);
  EXPECT_EQ(read_checkpoint(dir / "killed" / kCheckpointFile).phase, 2);
  spec.resume = true;
  LinearFlowModel c(99);
  const LoopResult rc = run_loop(spec, data.view(), c);
  EXPECT_EQ(rc.epochs_trained, 1);
  EXPECT_EQ(rc.adam_steps, ra.adam_steps);
  EXPECT_EQ(0, std::memcmp(a.params().data(), c.params().data(), a.params().size_bytes()));
  EXPECT_EQ(read_file(dir / "straight" / kMetricsFile), read_file(dir / "killed" / kMetricsFile));
  EXPECT_EQ(read_file(dir / "straight" / kCheckpointFile),
            read_file(dir / "killed" / kCheckpointFile));

  // Steps per epoch are the phase's own (100, 90, 80 samples: 4, 3, 3 batches of 32), and
  // phase 0, which has nothing to replay, trains as without replay; later phases do not.
  EXPECT_EQ(ra.adam_steps, 2u * (4 + 3 + 3));
  spec.replay = 0;
  spec.resume = false;
  spec.out_dir = dir / "off";
  LinearFlowModel d(3);
  const LoopResult rd = run_loop(spec, data.view(), d);
  EXPECT_EQ(value(ra.metrics, 0, 1, "val_loss"), value(rd.metrics, 0, 1, "val_loss"));
  EXPECT_NE(value(ra.metrics, 1, 0, "train_loss"), value(rd.metrics, 1, 0, "train_loss"));
  fs::remove_all(dir);
}

// The progress line counts an epoch's samples, replayed ones included, and reaches its total.
TEST(Loop, ReplayProgressCountsEveryTrainedSample) {
  const TrainData data = TrainData::from_sets({learnable_set(70, 1), learnable_set(50, 5)},
                                              learnable_set(20, 2), Scaling::Limits);
  RunSpec spec;
  spec.seed = 5;
  spec.epochs = 2;
  spec.quiet = true;
  spec.replay = 0.4;  // phase 1: 20 of its 50 samples replayed from phase 0's set
  LinearFlowModel m(3);
  ::testing::internal::CaptureStderr();
  {
    Progress progress("train exp 0", (70 + 50) * 2, "samples");
    run_loop(spec, data.view(), m, {}, &progress);
    progress.finish();
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("train exp 0: 240/240 samples (100%)"), std::string::npos) << err;
}

TEST(Loop, ResumeRefusesForeignOrDamagedCheckpoints) {
  const TrainData data =
      TrainData::from_sets({learnable_set(64, 1)}, learnable_set(20, 2), Scaling::Limits);
  const auto dir = temp_dir("refuse");
  RunSpec spec;
  spec.seed = 5;
  spec.epochs = 3;
  spec.quiet = true;
  spec.config_hash = "aaaa";
  spec.out_dir = dir;
  {
    LinearFlowModel m(3);
    EXPECT_THROW(run_loop(spec, data.view(), m, [](LoopEpoch&) { throw KillAt(); }), KillAt);
  }
  // The hook threw before the first checkpoint: nothing to resume, a fresh start works.
  {
    LinearFlowModel m(3);
    EXPECT_THROW(run_loop(spec, data.view(), m,
                          [](LoopEpoch& e) {
                            if (e.epoch == 2) throw KillAt();
                          }),
                 KillAt);
  }
  ASSERT_TRUE(fs::exists(dir / kCheckpointFile));
  auto resume_error = [&](RunSpec s) {
    s.resume = true;
    LinearFlowModel m(3);
    try {
      run_loop(s, data.view(), m);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  RunSpec other = spec;
  other.config_hash = "bbbb";
  EXPECT_NE(resume_error(other).find("another configuration"), std::string::npos)
      << resume_error(other);
  other = spec;
  other.seed = 6;
  EXPECT_NE(resume_error(other).find("another seed"), std::string::npos);
  other = spec;
  other.epochs = 1;  // the checkpoint is after epoch 1 (0-based) of 3
  EXPECT_NE(resume_error(other).find("outside"), std::string::npos) << resume_error(other);

  const std::string bytes = read_file(dir / kCheckpointFile);
  write_file_atomic(dir / kCheckpointFile, bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(resume_error(spec).find("truncated"), std::string::npos) << resume_error(spec);
  std::string flipped = bytes;
  flipped[100] ^= 1;
  write_file_atomic(dir / kCheckpointFile, flipped);
  EXPECT_NE(resume_error(spec).find("checksum"), std::string::npos);
  fs::remove_all(dir);
}

// A model whose loss turns non-finite at a given step, as a diverged run's does.
class DivergingModel final : public LoopModel {
 public:
  explicit DivergingModel(int finite_steps) : inner_(3), left_(finite_steps) {}
  std::span<float> params() override { return inner_.params(); }
  std::uint64_t layout_hash() const override { return inner_.layout_hash(); }
  nn::LossTerms train_step(const nn::Batch& b, std::uint64_t seed,
                           std::span<float> grads) override {
    nn::LossTerms t = inner_.train_step(b, seed, grads);
    if (left_-- <= 0) t.total = std::numeric_limits<double>::quiet_NaN();
    return t;
  }
  nn::LossTerms evaluate(const nn::Batch& b, float t) override { return inner_.evaluate(b, t); }

 private:
  LinearFlowModel inner_;
  int left_;
};

TEST(Loop, NonFiniteLossStopsTheRunNamingItAndKeepsTheLastCheckpoint) {
  const TrainData data =
      TrainData::from_sets({learnable_set(100, 1)}, learnable_set(40, 2), Scaling::Limits);
  const auto dir = temp_dir("diverge");
  RunSpec spec;
  spec.experiment = 4;
  spec.run = 7;
  spec.seed = 5;
  spec.epochs = 3;
  spec.batch = 32;  // 4 steps per epoch: the 7th step is epoch 2's third
  spec.quiet = true;
  spec.config_hash = "cafe";
  spec.out_dir = dir;
  DivergingModel m(6);
  try {
    run_loop(spec, data.view(), m);
    FAIL() << "a nan loss was accepted";
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("exp 4 run 7: training diverged at phase 0 epoch 2 step 3"), std::string::npos)
        << w;
    EXPECT_NE(w.find("last good checkpoint is kept"), std::string::npos) << w;
  }
  EXPECT_EQ(read_checkpoint(dir / kCheckpointFile).epoch, 0);
  const std::string csv = read_file(dir / kMetricsFile);
  EXPECT_EQ(csv.find("nan"), std::string::npos) << csv;
  EXPECT_EQ(csv.find(",1,-,"), std::string::npos) << csv;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace efference::train
