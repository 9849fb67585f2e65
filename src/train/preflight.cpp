#include "train/preflight.hpp"

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "train/checkpoint.hpp"

namespace efference::train {

std::vector<int> slice_runs(const JobOptions& opts) {
  std::vector<int> runs;
  const int last = opts.last_rep < 0 ? opts.reps : opts.last_rep;
  for (int r = opts.first_rep; r < last; ++r) runs.push_back(r);
  return runs;
}

void preflight(const TrainJob& job, const JobOptions& opts) {
  std::vector<std::filesystem::path> files{job.test};
  for (const AlsoTest& a : job.also_tests) files.push_back(a.test);
  for (const auto& phase : job.phases) files.insert(files.end(), phase.begin(), phase.end());
  for (const auto& f : files) {
    const data::DatasetInfo info = data::read_info(f);
    if (info.schema_version < data::kOldestTrainableSchema)
      throw InputError(f.string() + ": schema version " + std::to_string(info.schema_version) +
                       ", this build trains on versions " +
                       std::to_string(data::kOldestTrainableSchema) + " to " +
                       std::to_string(data::kSchemaVersion) + " (regenerate the dataset)");
  }
  if (!opts.resume || opts.out.empty()) return;
  for (int rep : slice_runs(opts)) {
    const auto path = run_dir(opts.out, job.experiment, rep) / kCheckpointFile;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) continue;
    const Checkpoint c = read_checkpoint(path);
    if (c.config_hash != job.config_hash)
      throw InputError("checkpoint " + path.string() +
                       ": written for another configuration (config hash " + c.config_hash +
                       ", this job " + job.config_hash + "); use another --out or drop --resume");
  }
}

}  // namespace efference::train
