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

# start_cluster NAME OFFSET: a scratch folder ($work, removed on exit), ports of this test's
# own (so a cluster already running here is not disturbed; OFFSET keeps tests apart), the
# local cluster started under $work/cluster, SLURM_CONF exported, and the shell in $work.
# On failure the cluster's and the jobs' logs are printed. Needs $src.
start_cluster() {
  work=$(mktemp -d "/tmp/efference-$1-XXXXXX")
  chmod 755 "$work"  # munged needs every directory above its socket executable by all
  export EFFERENCE_SLURMCTLD_PORT=$((20000 + ($$ + $2) % 20000))
  export EFFERENCE_SLURMD_PORT=$((40001 + ($$ + $2) % 20000))
  trap stop_cluster EXIT
  bash "$src/slurm/local-cluster.sh" start "$work/cluster"
  export SLURM_CONF=$work/cluster/slurm.conf
  cd "$work"
}

stop_cluster() {
  rc=$?
  # Command substitutions run this trap too (bash 5.2): only the script itself cleans up.
  [ "$BASHPID" = "$$" ] || return 0
  if [ $rc -ne 0 ] && [ $rc -ne 77 ]; then
    for f in "$work"/cluster/log/* "$work"/cluster-out/slurm/*; do
      [ -e "$f" ] && { echo "== $f"; tail -n 20 "$f"; }
    done
  fi
  cd /
  bash "$src/slurm/local-cluster.sh" stop "$work/cluster" || true
  rm -rf "$work"
}

# Waits until the queue is empty (at most 5 minutes); fails naming what is still queued.
wait_for_queue() {
  for _ in $(seq 600); do
    squeue -h 2>/dev/null | grep -q . || break
    sleep 0.5
  done
  if squeue -h | grep -q .; then echo "FAIL: jobs still queued"; squeue; exit 1; fi
}
