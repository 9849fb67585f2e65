#include "experiment/runner.hpp"

#include <cstdio>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "data/dataset.hpp"
#include "generate/pipeline.hpp"
#include "report/report.hpp"

namespace efference::experiment {

namespace {

// Generates the dataset unless its file exists with the same configuration.
bool ensure_dataset(const DatasetSpec& d, const RunOptions& o) {
  if (std::filesystem::exists(d.file)) {
    const data::DatasetInfo info = data::read_info(d.file);
    if (info.config_hash != d.job.hash)
      throw InputError(d.file.string() + ": holds configuration " + info.config_hash +
                       ", the job asks for " + d.job.hash +
                       " (the name carries the hash: the file was renamed or edited); "
                       "delete it to regenerate");
    if (!o.quiet)
      std::fprintf(stderr, "dataset %s: reusing %s (%lld samples)\n", d.name.c_str(),
                   d.file.c_str(), static_cast<long long>(info.samples));
    return false;
  }
  std::filesystem::create_directories(d.file.parent_path().empty() ? "." : d.file.parent_path());
  generate::RunOptions g;
  g.threads = o.threads;
  g.quiet = o.quiet;
  const generate::RunResult r = generate::generate_dataset(d.job, d.file, g);
  if (!o.quiet)
    std::fprintf(stderr, "dataset %s: wrote %s (%lld samples in %.1f s)\n", d.name.c_str(),
                 d.file.c_str(), static_cast<long long>(r.samples), r.wall_s);
  return true;
}

}  // namespace

RunSummary run_experiment(const ExperimentJob& job, const RunOptions& o) {
  RunSummary s;
  for (const DatasetSpec& d : job.datasets) (ensure_dataset(d, o) ? s.generated : s.reused)++;

  std::filesystem::create_directories(o.out);
  write_file_atomic(o.out / "job.toml", "# efference " + efference_version() + "\n# config hash " +
                                            job.config_hash + "\n" + job.canonical);
  std::optional<attenuate::DetectionImages> images;
  std::optional<attenuate::EpochDetector> detector;
  if (job.detect.enabled) {
    images.emplace(attenuate::load_detection_images(job.train.test));
    detector.emplace(*images, job.detect.conditions, job.detect.threshold);
    if (!o.quiet) {
      long raw = 0;
      for (int c : detector->raw_counts()) raw += c;
      std::fprintf(stderr,
                   "detect: %zu conditions after every epoch on %lld test images; raw: %.3f "
                   "markers per image\n",
                   job.detect.conditions.size(), static_cast<long long>(images->count),
                   static_cast<double>(raw) / static_cast<double>(images->count));
    }
  }
  train::JobOptions t;
  t.reps = o.reps > 0 ? o.reps : job.reps;
  t.threads = o.threads;
  t.out = o.out;
  t.resume = o.resume;
  t.quiet = o.quiet;
  s.reps = t.reps;
  train::run_job(job.train, t,
                 detector ? attenuate::detection_hook(*detector)
                          : std::function<void(int, train::EpochEnd&)>{});

  s.metrics = o.out / train::kMetricsFile;
  const report::Analysis a = report::analyse(report::read_metrics_csv(s.metrics), {});
  report::write_tables(a, o.out / "analysis");
  s.tables = o.out / "analysis" / "tables";
  if (!o.quiet) std::fputs(report::summary_text(a).c_str(), stderr);
  return s;
}

}  // namespace efference::experiment
