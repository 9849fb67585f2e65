# Sourced by the tests/slurm scripts that start the local cluster (slurm/local-cluster.sh).

# Exit 77 (ctest's skip) where the cluster cannot start: its daemons need root, slurm-wlm
# and munge.
require_cluster() {
  [ "$(id -u)" -eq 0 ] || { echo "skip: the local cluster's daemons need root"; exit 77; }
  command -v slurmctld >/dev/null && command -v munged >/dev/null ||
    { echo "skip: slurm-wlm or munge missing"; exit 77; }
}

# write_job FILE SOURCE_DIR SAMPLES EPOCHS: the 2-run exp. 1 job the cluster tests submit.
write_job() {
  cat > "$1" <<JOB
[run]
reps = 2

[[dataset]]
name = "ds1"
scenario = "$2/datasets/ds1.toml"
samples = $3
set = ["dataset.episode_samples=100"]

[train]
experiment = 1
phases = ["ds1"]
test = "ds1"
epochs = $4

[detect]
JOB
}
