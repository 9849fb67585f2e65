// The trainer with the real model (nn::Model) and real dataset files: thread-count
// determinism, kill-and-resume, learning, the job's [train] table and bad-input errors.
#include "train/trainer.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <omp.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "config/config.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "dataset_file.hpp"
#include "fake_model.hpp"
#include "run_helpers.hpp"
#include "train/job.hpp"
#include "train/loader.hpp"

namespace efference::train {
namespace {

namespace fs = std::filesystem;
using testing::learnable_set;

fs::path temp_dir(const std::string& name) { return testing::temp_dir("efference_trainer", name); }

using testing::value;

struct ThreadScope {
  explicit ThreadScope(int n) : saved(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadScope() { omp_set_num_threads(saved); }
  int saved;
};

RunSpec small_spec(const nn::ModelOptions& opts, int epochs) {
  RunSpec s;
  s.seed = 1234;
  s.model = opts;
  s.epochs = epochs;
  s.quiet = true;
  s.config_hash = "test";
  return s;
}

std::vector<float> train_with_threads(const RunSpec& spec, const TrainData& data, int threads) {
  ThreadScope t(threads);
  return train_run(spec, data).params;
}

TEST(Trainer, SameSeedSameBytesForOneAndTwoThreads) {
  // 70 samples: two full batches and a partial one, so sharding of a short batch is covered.
  const TrainData data =
      TrainData::from_sets({learnable_set(70, 1)}, learnable_set(20, 2), Scaling::Limits);
  for (const auto& opts : {nn::ModelOptions::paper(), nn::ModelOptions::as_coded()}) {
    const RunSpec spec = small_spec(opts, 1);
    const auto one = train_with_threads(spec, data, 1);
    const auto two = train_with_threads(spec, data, 2);
    ASSERT_EQ(one.size(), two.size());
    EXPECT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(float)))
        << (opts.custom_fusion_pass ? "as-coded" : "paper");
    // And the run did train: the weights moved from their initialisation.
    nn::Model init(opts, derive_seed(spec.seed, "init"));
    EXPECT_NE(0, std::memcmp(one.data(), init.params().data(), one.size() * sizeof(float)));
  }
}

TEST(Trainer, KillAndResumeMatchesAnUninterruptedRun) {
  const TrainData data =
      TrainData::from_sets({learnable_set(64, 1)}, learnable_set(20, 2), Scaling::Limits);
  const auto dir = temp_dir("resume");
  RunSpec spec = small_spec(nn::ModelOptions::paper(), 2);
  spec.out_dir = dir / "straight";
  const RunResult a = train_run(spec, data);

  spec.out_dir = dir / "killed";
  struct Killed : std::runtime_error {
    Killed() : std::runtime_error("killed") {}
  };
  EXPECT_THROW(train_run(spec, data,
                         [](EpochEnd& e) {
                           if (e.epoch == 1) throw Killed();
                         }),
               Killed);
  spec.resume = true;
  const RunResult b = train_run(spec, data);
  EXPECT_EQ(b.loop.epochs_trained, 1);
  ASSERT_EQ(a.params.size(), b.params.size());
  EXPECT_EQ(0, std::memcmp(a.params.data(), b.params.data(), a.params.size() * sizeof(float)));
  EXPECT_EQ(read_file(dir / "straight" / kMetricsFile), read_file(dir / "killed" / kMetricsFile));
  EXPECT_EQ(read_file(dir / "straight" / kCheckpointFile),
            read_file(dir / "killed" / kCheckpointFile));
  fs::remove_all(dir);
}

// With replay the second phase's batches mix both sets; the bytes still do not depend on the
// thread count, and a run killed in the replaying phase resumes to the same checkpoint.
TEST(Trainer, ReplaySameBytesForOneAndTwoThreadsAndAfterAResume) {
  const TrainData data = TrainData::from_sets({learnable_set(48, 1), learnable_set(40, 3)},
                                              learnable_set(20, 2), Scaling::Limits);
  const auto dir = temp_dir("replay");
  RunSpec spec = small_spec(nn::ModelOptions::as_coded(), 2);
  spec.replay = 0.5;
  const auto one = train_with_threads(spec, data, 1);
  const auto two = train_with_threads(spec, data, 2);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(float)));
  RunSpec off = spec;
  off.replay = 0;
  EXPECT_NE(one, train_with_threads(off, data, 1));

  spec.out_dir = dir / "straight";
  const RunResult a = train_run(spec, data);
  EXPECT_EQ(a.params, one);
  spec.out_dir = dir / "killed";
  struct Killed : std::runtime_error {
    Killed() : std::runtime_error("killed") {}
  };
  EXPECT_THROW(train_run(spec, data,
                         [](EpochEnd& e) {
                           if (e.phase == 1 && e.epoch == 1) throw Killed();
                         }),
               Killed);
  spec.resume = true;
  const RunResult b = train_run(spec, data);
  EXPECT_EQ(b.loop.epochs_trained, 1);
  EXPECT_EQ(a.params, b.params);
  EXPECT_EQ(read_file(dir / "straight" / kMetricsFile), read_file(dir / "killed" / kMetricsFile));
  EXPECT_EQ(read_file(dir / "straight" / kCheckpointFile),
            read_file(dir / "killed" / kCheckpointFile));
  fs::remove_all(dir);
}

TEST(Trainer, LearnsALearnableFlowFromDatasetFiles) {
  // Flow is a function of the commands (fake_model.hpp). Through the whole path: HDF5 file,
  // 95/5 split, scaling by joint limits, the paper's model.
  const auto dir = temp_dir("learn");
  testing::write_dataset(dir / "learn.h5", learnable_set(640, 1, true), 64);
  const TrainData data = TrainData::load({{dir / "learn.h5"}}, dir / "learn.h5", Scaling::Limits);
  ASSERT_EQ(data.view().phases[0]->count, 608);
  ASSERT_EQ(data.test().count, 32);
  // Dropout off and a larger step: a unit test gets 95 steps, where DS1 gets 7,420; the
  // paper's settings on DS1 are the slow-labelled test.
  nn::ModelOptions opts = nn::ModelOptions::paper();
  opts.dropout = 0.0;
  RunSpec spec = small_spec(opts, 5);
  spec.adam.lr = 3e-3;
  const RunResult r = train_run(spec, data);
  const double baseline = testing::mean_flow_loss(*data.view().phases[0], data.test());
  std::printf("mean-flow loss %.6g; val_loss per epoch:", baseline);
  for (int e = 0; e < 5; ++e) std::printf(" %.6g", value(r.loop.metrics, 0, e, "val_loss"));
  std::printf("\n");
  for (int e = 1; e < 5; ++e)
    EXPECT_LT(value(r.loop.metrics, 0, e, "val_loss"), value(r.loop.metrics, 0, e - 1, "val_loss"));
  EXPECT_LT(value(r.loop.metrics, 0, 4, "val_main"), 0.5 * baseline);
  fs::remove_all(dir);
}

TEST(Trainer, RepsInParallelEqualRepsInSequence) {
  const auto dir = temp_dir("reps");
  testing::write_dataset(dir / "d.h5", learnable_set(80, 1));
  const auto cfg =
      config::Config::parse("[train]\nepochs = 1\nphases = [\"" + (dir / "d.h5").string() +
                                "\"]\ntest = \"" + (dir / "d.h5").string() + "\"\n",
                            "reps.toml");
  const TrainJob job = read_train_job(cfg);
  cfg.finish();
  JobOptions o;
  o.reps = 3;
  o.quiet = true;
  o.threads = 2;  // runs 0 and 1 one per thread, then run 2 on both threads
  o.out = dir / "par";
  const auto par = run_job(job, o);
  o.threads = 1;
  o.out = dir / "seq";
  const auto seq = run_job(job, o);
  EXPECT_EQ(read_file(dir / "par" / kMetricsFile), read_file(dir / "seq" / kMetricsFile));
  for (int r = 0; r < 3; ++r) EXPECT_EQ(par[r].params, seq[r].params);
  EXPECT_NE(par[0].params, par[1].params);  // independently seeded
  EXPECT_NE(par[1].params, par[2].params);
  EXPECT_TRUE(fs::exists(run_dir(dir / "par", 1, 2) / kCheckpointFile));
  fs::remove_all(dir);
}

std::string load_error(const fs::path& p) {
  try {
    TrainData::load({{p}}, p, Scaling::Limits);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Trainer, BadDatasetsGiveErrorsNamingTheFile) {
  const auto dir = temp_dir("bad");
  SampleSet raw = learnable_set(40, 1);
  raw.flow[5 * kPixels + 17] = std::numeric_limits<float>::quiet_NaN();
  testing::write_dataset(dir / "nan.h5", raw);
  const std::string nan = load_error(dir / "nan.h5");
  EXPECT_NE(nan.find("nan.h5"), std::string::npos) << nan;
  EXPECT_NE(nan.find("flow"), std::string::npos) << nan;

  // Finite but absurd (issue 13, item 2): refused with the field, sample and range.
  SampleSet angle = learnable_set(40, 1);
  angle.joints[3 * kJoints + 2] = 3e38f;
  testing::write_dataset(dir / "angle.h5", angle);
  const std::string a = load_error(dir / "angle.h5");
  EXPECT_NE(a.find("angle.h5: /samples/joints of sample 3, joint 2"), std::string::npos) << a;
  EXPECT_NE(a.find("beyond what its hinge can read"), std::string::npos) << a;
  SampleSet command = learnable_set(40, 1);
  command.commands[5 * kJoints + 1] = -20.0f;  // shoulder roll: limits [0, 160.8]
  testing::write_dataset(dir / "command.h5", command);
  const std::string c = load_error(dir / "command.h5");
  EXPECT_NE(c.find("command.h5: /samples/commands of sample 5, joint 1"), std::string::npos) << c;
  SampleSet flow = learnable_set(40, 1);
  flow.flow[7 * kPixels] = -1e30f;
  testing::write_dataset(dir / "flow.h5", flow);
  const std::string fl = load_error(dir / "flow.h5");
  EXPECT_NE(fl.find("flow.h5: /samples/flow of sample 7"), std::string::npos) << fl;

  testing::write_dataset(dir / "v1.h5", learnable_set(40, 1));
  {
    const hid_t f = H5Fopen((dir / "v1.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t a = H5Aopen(f, "schema_version", H5P_DEFAULT);
    const std::int32_t v = 99;  // no build reads it
    H5Awrite(a, H5T_NATIVE_INT32, &v);
    H5Aclose(a);
    H5Fclose(f);
  }
  const std::string v1 = load_error(dir / "v1.h5");
  EXPECT_NE(v1.find("v1.h5"), std::string::npos) << v1;
  EXPECT_NE(v1.find("schema"), std::string::npos) << v1;

  write_file_atomic(dir / "text.h5", "not hdf5");
  EXPECT_NE(load_error(dir / "text.h5").find("text.h5"), std::string::npos);
  EXPECT_NE(load_error(dir / "missing.h5").find("missing.h5"), std::string::npos);
  fs::remove_all(dir);
}

TEST(TrainJob, ReadsTheTrainTableWithPresetsAndOverrides) {
  const std::string text =
      "[train]\nexperiment = 4\nseed = 9\nphases = [\"a.h5\", \"a.h5, b.h5\"]\ntest = \"t.h5\"\n"
      "variant = \"as-coded\"\naux_decoder = \"shared\"\n";
  const auto cfg =
      config::Config::parse(text, "job.toml", {"train.epochs=3", "train.output_init=0.1"});
  const TrainJob job = read_train_job(cfg);
  cfg.finish();
  EXPECT_EQ(job.experiment, 4);
  EXPECT_EQ(job.epochs, 3);
  ASSERT_EQ(job.phases.size(), 2u);
  EXPECT_EQ(job.phases[1].size(), 2u);
  EXPECT_EQ(job.phases[1][1], fs::path("b.h5"));
  EXPECT_EQ(job.scaling, Scaling::AsCoded);  // follows the variant
  EXPECT_TRUE(job.model.custom_fusion_pass);
  EXPECT_EQ(job.model.aux_decoder, nn::AuxDecoder::Shared);  // the override wins
  EXPECT_EQ(job.adam.eps, 1e-7);
  EXPECT_EQ(job.model.output_init, 0.1);
  EXPECT_NE(run_seed(job, 0), run_seed(job, 1));

  auto error = [](const std::string& t) {
    try {
      const auto c = config::Config::parse(t, "bad.toml");
      read_train_job(c);
      c.finish();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("[train]\ntest = \"t.h5\"\n").find("phases"), std::string::npos);
  EXPECT_NE(error("[train]\nphases = [\"a\"]\ntest = \"t\"\nvariant = \"fast\"\n").find("variant"),
            std::string::npos);
  EXPECT_NE(error("[train]\nphases = [\"a\"]\ntest = \"t\"\nepoch = 3\n").find("epoch"),
            std::string::npos);
  EXPECT_NE(error("[train]\nphases = [\"a\"]\n").find("test"), std::string::npos);
  EXPECT_NE(error("[train]\nphases = [\"a\"]\ntest = \"t\"\noutput_init = 2\n").find("output_init"),
            std::string::npos);

  // Further test sets, each another experiment's.
  const auto also = config::Config::parse(
      "[train]\nexperiment = 4\nphases = [\"a\"]\ntest = \"t\"\n[[train.also_test]]\n"
      "experiment = 5\ntest = \"u\"\n",
      "also.toml");
  const TrainJob j = read_train_job(also);
  also.finish();
  ASSERT_EQ(j.also_tests.size(), 1u);
  EXPECT_EQ(j.also_tests[0].experiment, 5);
  EXPECT_EQ(j.also_tests[0].test, fs::path("u"));
  EXPECT_EQ(run_spec(j, 0, {}).also_experiments, std::vector<int>{5});
  const std::string head = "[train]\nexperiment = 4\nphases = [\"a\"]\ntest = \"t\"\n";
  EXPECT_NE(error(head + "[[train.also_test]]\ntest = \"u\"\n").find("needs an experiment"),
            std::string::npos);
  EXPECT_NE(error(head + "[[train.also_test]]\nexperiment = 5\n").find("test"), std::string::npos);
  EXPECT_NE(error(head + "[[train.also_test]]\nexperiment = 5\ntest = \"u\"\n[[train.also_test]]\n"
                         "experiment = 5\ntest = \"v\"\n")
                .find("experiment 5 is already"),
            std::string::npos);
}

TrainJob read_replay_job(const std::string& text, const std::vector<std::string>& sets = {}) {
  const auto c = config::Config::parse(text, "replay.toml", sets);
  TrainJob job = read_train_job(c);
  c.finish();
  return job;
}

TEST(TrainJob, ReadsReplayAndRefusesWhatItCannotDo) {
  const std::string two = "[train]\nphases = [\"a.h5\", \"b.h5\"]\ntest = \"t.h5\"\n";
  EXPECT_EQ(read_replay_job(two).replay, 0.0);  // off by default
  EXPECT_EQ(run_spec(read_replay_job(two), 0, {}).replay, 0.0);
  const TrainJob on = read_replay_job(two + "replay = 0.25\n");
  EXPECT_EQ(on.replay, 0.25);
  EXPECT_EQ(run_spec(on, 0, {}).replay, 0.25);
  EXPECT_EQ(read_replay_job(two, {"train.replay=0.2"}).replay, 0.2);
  EXPECT_NE(read_replay_job(two).config_hash, on.config_hash);
  // A combined entry is another training set than its parts.
  EXPECT_EQ(read_replay_job(
                "[train]\nphases = [\"a.h5\", \"a.h5,b.h5\"]\ntest = \"t.h5\"\nreplay = 0.1\n")
                .replay,
            0.1);

  const auto error = [](const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
      read_replay_job(text, sets);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // File, line, key and what was expected.
  const std::string one_too_many = error(two + "replay = 1\n");
  EXPECT_NE(one_too_many.find("replay.toml:4"), std::string::npos) << one_too_many;
  EXPECT_NE(one_too_many.find("key 'train.replay': expected a fraction in [0, 1) of each "
                              "epoch's samples, got 1"),
            std::string::npos)
      << one_too_many;
  EXPECT_NE(error(two + "replay = -0.1\n").find("[0, 1)"), std::string::npos);
  EXPECT_NE(error(two + "replay = \"some\"\n").find("expected a number"), std::string::npos);
  const std::string set = error(two, {"train.replay=1.5"});
  EXPECT_NE(set.find("--set train.replay=1.5"), std::string::npos) << set;
  EXPECT_NE(set.find("got 1.5"), std::string::npos) << set;
  // Nothing to replay: refused rather than silently a no-op.
  const std::string single = error("[train]\nphases = [\"a.h5\"]\ntest = \"t.h5\"\nreplay = 0.2\n");
  EXPECT_NE(single.find("replay.toml:4"), std::string::npos) << single;
  EXPECT_NE(single.find("nothing to replay (a single phase in train.phases); expected 0"),
            std::string::npos)
      << single;
  const std::string same =
      error("[train]\nphases = [\"a.h5\", \"a.h5\"]\ntest = \"t.h5\"\nreplay = 0.2\n");
  EXPECT_NE(same.find("every phase on the same datasets"), std::string::npos) << same;
  // Off needs nothing.
  EXPECT_EQ(read_replay_job("[train]\nphases = [\"a.h5\"]\ntest = \"t.h5\"\nreplay = 0\n").replay,
            0.0);
}

// The mask rows binarise at the spec's threshold (the job's [detect] threshold): a higher one
// masks fewer pixels, the training itself is the same.
TEST(Trainer, MaskRowsUseTheRunsThreshold) {
  const TrainData data =
      TrainData::from_sets({learnable_set(64, 1)}, learnable_set(20, 2), Scaling::Limits);
  RunSpec spec = small_spec(nn::ModelOptions::paper(), 1);
  const RunResult low = train_run(spec, data);
  spec.mask_threshold = 1e6f;
  const RunResult high = train_run(spec, data);
  EXPECT_GT(value(low.loop.metrics, 0, 0, "main_masked"), 0.0);
  EXPECT_EQ(value(high.loop.metrics, 0, 0, "main_masked"), 0.0);
  EXPECT_EQ(value(low.loop.metrics, 0, 0, "val_loss"), value(high.loop.metrics, 0, 0, "val_loss"));
  EXPECT_EQ(low.params, high.params);
}

}  // namespace
}  // namespace efference::train
