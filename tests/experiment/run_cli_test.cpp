// `efference run` as a user runs it (EFFERENCE_BINARY), on a job of 400 samples: datasets
// generated once and reused, markers rows for every condition, the analysis written, the
// same bytes for 1 and 2 threads and after a resume, bad names reported with file and line.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "common/run_cli.hpp"
#include "common/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using efference::testing::slurp;

using Result = efference::testing::CliResult;
using efference::testing::run_cli;

std::string job_text(const std::string& phases) {
  return "[run]\nreps = 2\n\n[[dataset]]\nname = \"ds1\"\nscenario = \"" +
         std::string(EFFERENCE_SOURCE_DIR) +
         "/datasets/ds1.toml\"\nsamples = 400\nset = [\"dataset.episode_samples=100\"]\n\n"
         "[train]\nexperiment = 1\nphases = " +
         phases + "\ntest = \"ds1\"\nepochs = 2\n\n[detect]\n";
}

int count_lines_with(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(Run, GeneratesTrainsDetectsAndAnalyses) {
  efference::testing::TempDir dir("efference-run", "job");
  const fs::path job = dir.path / "job.toml", data = dir.path / "data";
  std::ofstream(job) << job_text("[\"ds1\"]");
  const std::string common = "run " + job.string() + " --data " + data.string();

  const Result a =
      run_cli(common + " --out " + (dir.path / "a").string() + " --threads 2", dir.path);
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.err.find("run: 1 datasets generated, 0 reused; 2 of 2 runs trained"),
            std::string::npos)
      << a.err;
  // The split of the runs' time, which the reproductions report.
  EXPECT_NE(a.err.find("time in the runs of exp 1 (summed over 2 runs, this call): training "),
            std::string::npos)
      << a.err;
  const std::string csv = slurp(dir.path / "a" / "metrics.csv");
  // 8 conditions x 2 runs x 2 epochs of markers rows.
  EXPECT_EQ(count_lines_with(csv, ",markers,"), 32) << csv;
  EXPECT_EQ(count_lines_with(csv, ",raw,markers,"), 4);
  EXPECT_TRUE(fs::exists(dir.path / "a" / "analysis" / "tables" / "summary.txt"));
  EXPECT_TRUE(fs::exists(dir.path / "a" / "job.toml"));
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(data)) ++files;
  EXPECT_EQ(files, 1);  // one dataset, no temporary left
  // What the run records beside its metrics, and the report of `efference compare` showing it.
  EXPECT_NE(slurp(dir.path / "a" / "job.toml").find("\n# libraries "), std::string::npos);
  const std::string stages = slurp(dir.path / "a" / "stages.csv");
  EXPECT_EQ(stages.rfind("stage,what,seconds\ngenerate,ds1,", 0), 0u) << stages;
  EXPECT_NE(stages.find("\ntrain,training steps (2 runs),"), std::string::npos) << stages;
  EXPECT_NE(stages.find("\ntrain,detection (2 runs),"), std::string::npos) << stages;
  EXPECT_NE(stages.find("\nanalyse,statistics,"), std::string::npos) << stages;
  const std::string paper = std::string(EFFERENCE_SOURCE_DIR) + "/analysis/paper.toml";
  const Result cmp = run_cli("compare " + (dir.path / "a").string() + " --paper " + paper +
                                 " --out " + (dir.path / "cmp").string() + " --no-figures",
                             dir.path);
  ASSERT_EQ(cmp.code, 0) << cmp.err;
  const std::string html = slurp(dir.path / "cmp" / "report.html");
  EXPECT_NE(html.find("<dt>seed</dt><dd>"), std::string::npos);
  EXPECT_NE(html.find("<dt>libraries</dt><dd>"), std::string::npos);
  EXPECT_NE(html.find("<dd>exp 1: 2 runs (0-1), 1 phase of 2 epochs</dd>"), std::string::npos);
  EXPECT_NE(html.find("<td>generate: ds1</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>analyse: statistics</td>"), std::string::npos);

  // One thread, the dataset reused: the same metrics. A resume of the finished runs: again.
  const Result b =
      run_cli(common + " --out " + (dir.path / "b").string() + " --threads 1", dir.path);
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.err.find("run: 0 datasets generated, 1 reused"), std::string::npos) << b.err;
  EXPECT_EQ(slurp(dir.path / "b" / "metrics.csv"), csv);
  const Result c = run_cli(common + " --out " + (dir.path / "b").string() + " --resume", dir.path);
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(slurp(dir.path / "b" / "metrics.csv"), csv);

  // Other data under the same --out: the checkpoints are refused, not silently reused. (The
  // job's own `samples` must still count as a known key when --samples overrides it.)
  const Result d =
      run_cli(common + " --out " + (dir.path / "b").string() + " --resume --samples 300", dir.path);
  EXPECT_EQ(d.code, 2) << d.err;
  EXPECT_NE(d.err.find("written for another configuration"), std::string::npos) << d.err;
  EXPECT_EQ(slurp(dir.path / "b" / "metrics.csv"), csv);
}

TEST(Run, StagesAndSlicesMergeToTheBytesOfOneRun) {
  // What a SLURM array does: generate once, train the runs as separate tasks in any order,
  // then merge and analyse; against the whole job in one call.
  efference::testing::TempDir dir("efference-run", "slices");
  const fs::path job = dir.path / "job.toml", data = dir.path / "data";
  std::ofstream(job) << job_text("[\"ds1\"]");
  const std::string common = "run " + job.string() + " --data " + data.string();
  const std::string whole = (dir.path / "whole").string(), sliced = (dir.path / "sliced").string();

  // A train task before the dataset exists is refused rather than generating it at once
  // with the other tasks.
  const Result early = run_cli(common + " --out " + sliced + " --stage train --runs 0", dir.path);
  EXPECT_EQ(early.code, 2) << early.err;
  EXPECT_NE(early.err.find("run --stage generate first"), std::string::npos) << early.err;

  ASSERT_EQ(run_cli(common + " --out " + whole, dir.path).code, 0);
  // The generate stage writes only under --data: it needs no --out; the other stages do.
  const Result gen = run_cli(common + " --stage generate", dir.path);
  ASSERT_EQ(gen.code, 0) << gen.err;
  EXPECT_NE(gen.err.find("run: 0 datasets generated, 1 reused, under " + data.string()),
            std::string::npos)
      << gen.err;
  EXPECT_EQ(gen.err.find("runs trained"), std::string::npos) << gen.err;
  const Result no_out = run_cli(common + " --stage train --runs 0", dir.path);
  EXPECT_EQ(no_out.code, 2) << no_out.err;
  EXPECT_NE(no_out.err.find("missing --out DIR"), std::string::npos) << no_out.err;
  const Result t1 = run_cli(common + " --out " + sliced + " --stage train --runs 1:2", dir.path);
  ASSERT_EQ(t1.code, 0) << t1.err;
  EXPECT_NE(t1.err.find("1 of 2 runs trained; not analysed"), std::string::npos) << t1.err;
  EXPECT_FALSE(fs::exists(fs::path(sliced) / "metrics.csv"));
  // Analysing before every run has finished names the missing run.
  const Result partial = run_cli(common + " --out " + sliced + " --stage analyse", dir.path);
  EXPECT_EQ(partial.code, 2) << partial.err;
  EXPECT_NE(partial.err.find("run00/checkpoint.bin: missing"), std::string::npos) << partial.err;
  ASSERT_EQ(
      run_cli(common + " --out " + sliced + " --stage train --runs 0 --threads 1", dir.path).code,
      0);
  ASSERT_EQ(run_cli(common + " --out " + sliced + " --stage analyse", dir.path).code, 0);
  EXPECT_EQ(slurp(fs::path(sliced) / "metrics.csv"), slurp(fs::path(whole) / "metrics.csv"));
  // Each task records its stages' times in a file of its own.
  EXPECT_NE(slurp(fs::path(sliced) / "stages-runs-0-1.csv").find("\ntrain,training steps (1 run),"),
            std::string::npos);
  EXPECT_NE(slurp(fs::path(sliced) / "stages-runs-1-2.csv").find("\ntrain,training steps (1 run),"),
            std::string::npos);
  EXPECT_EQ(slurp(fs::path(sliced) / "stages.csv").find("\ntrain,"), std::string::npos);
  EXPECT_NE(slurp(fs::path(sliced) / "stages.csv").find("\nanalyse,statistics,"),
            std::string::npos);
  EXPECT_EQ(slurp(fs::path(sliced) / "analysis" / "tables" / "summary.txt"),
            slurp(fs::path(whole) / "analysis" / "tables" / "summary.txt"));
  EXPECT_EQ(run_cli(common + " --out " + sliced + " --stage train --runs 1:3", dir.path).code, 2);
}

// Two collections: the job's ds1 and a ds2 (DS3's scenario: a ball every second) that is
// only ever tested on.
std::string two_set_job(const std::string& test, const std::string& also) {
  std::string t = job_text("[\"ds1\"]");
  t.insert(t.find("[train]"), "[[dataset]]\nname = \"ds2\"\nscenario = \"" +
                                  std::string(EFFERENCE_SOURCE_DIR) +
                                  "/datasets/ds3.toml\"\nsamples = 400\n"
                                  "set = [\"dataset.episode_samples=100\"]\n\n");
  const std::string was = "test = \"ds1\"";
  t.replace(t.find(was), was.size(), "test = \"" + test + "\"");
  if (!also.empty())
    t.insert(t.find("[detect]"),
             "[[train.also_test]]\nexperiment = 2\ntest = \"" + also + "\"\n\n");
  return t;
}

std::string rows_of(const std::string& csv, const std::string& experiment, const std::string& as) {
  std::string out;
  std::size_t p = csv.find('\n') + 1;
  while (p < csv.size()) {
    const std::size_t e = csv.find('\n', p);
    const std::string line = csv.substr(p, e - p + 1);
    if (line.rfind(experiment + ",", 0) == 0) out += as + line.substr(experiment.size());
    p = e + 1;
  }
  return out;
}

TEST(Run, AlsoTestReportsTheSameRunsOnAnotherSetAsAnotherExperiment) {
  // Exps. 4 and 5 train alike (jobs/exp4+5.toml): one training, tested on both sets. Its
  // rows are those of the job tested on either set alone, markers included.
  efference::testing::TempDir dir("efference-run", "also");
  const fs::path data = dir.path / "data";
  const auto run = [&](const std::string& name, const std::string& text) {
    const fs::path job = dir.path / (name + ".toml");
    std::ofstream(job) << text;
    const Result r = run_cli("run " + job.string() + " --data " + data.string() + " --out " +
                                 (dir.path / name).string() + " --threads 2",
                             dir.path);
    EXPECT_EQ(r.code, 0) << r.err;
    return slurp(dir.path / name / "metrics.csv");
  };
  const std::string both = run("both", two_set_job("ds1", "ds2"));
  const std::string alone1 = run("alone1", two_set_job("ds1", ""));
  const std::string alone2 = run("alone2", two_set_job("ds2", ""));
  EXPECT_EQ(count_lines_with(both, ",markers,"), 64) << both;
  EXPECT_EQ(rows_of(both, "1", "1"), rows_of(alone1, "1", "1"));
  EXPECT_EQ(rows_of(both, "2", "1"), rows_of(alone2, "1", "1"));
  EXPECT_NE(rows_of(both, "2", "1"), rows_of(both, "1", "1"));  // two sets, two results
  EXPECT_TRUE(fs::exists(dir.path / "both" / "analysis" / "tables" / "summary.txt"));

  // An experiment number reported twice is refused, naming the line.
  const fs::path bad = dir.path / "bad.toml";
  std::string text = two_set_job("ds1", "ds2");
  text.replace(text.find("experiment = 2"), 14, "experiment = 1");
  std::ofstream(bad) << text;
  const Result r = run_cli(
      "run " + bad.string() + " --data " + data.string() + " --out " + (dir.path / "bad").string(),
      dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(bad.string() + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("experiment 1 is already this job's"), std::string::npos) << r.err;
}

TEST(Run, UnknownDatasetNameNamesFileAndLine) {
  efference::testing::TempDir dir("efference-run", "bad");
  const fs::path job = dir.path / "job.toml";
  std::ofstream(job) << job_text("[\"ds1\", \"ds9\"]");
  const Result r = run_cli("run " + job.string() + " --data " + (dir.path / "data").string() +
                               " --out " + (dir.path / "o").string(),
                           dir.path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(job.string() + ":12"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'ds9' is neither a [[dataset]] name (ds1)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path / "data"));  // nothing generated before the error
}

}  // namespace
