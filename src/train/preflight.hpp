#pragma once
// What a training job checks before it writes anything into its output directory: the
// datasets are readable HDF5 files of this schema, and with --resume every checkpoint there
// belongs to this configuration. Only then is the job's configuration recorded beside the
// checkpoints (train_config.toml, job.toml), so a refused job leaves the provenance of the
// earlier one intact.
#include "train/job.hpp"

namespace efference::train {

// Throws InputError naming the dataset or the checkpoint (IoError if unreadable).
void preflight(const TrainJob& job, const JobOptions& opts);

// The runs a job (or its slice) trains: opts.first_rep .. last_rep-1.
std::vector<int> slice_runs(const JobOptions& opts);

}  // namespace efference::train
