#!/usr/bin/env bash
# A real single-node SLURM cluster (slurm/local-cluster.sh) runs a small experiment job as
# slurm/submit.sh submits it: generate, a 2-task train array, analyse. Its metrics.csv,
# summary and checkpoints must be the same bytes as `efference run` of the same job locally.
#   array_matches_local.sh SOURCE_DIR EFFERENCE_BINARY
# Exit 77 (skipped) when not root or SLURM is not installed: the daemons run as root here.
set -euo pipefail
src=$1 bin=$2
. "$(dirname "$0")/common.sh"
require_cluster
work=$(mktemp -d /tmp/efference-slurm-XXXXXX)
chmod 755 "$work"  # munged needs every directory above its socket executable by all
# Ports of our own, so a cluster already running on this machine is not disturbed.
export EFFERENCE_SLURMCTLD_PORT=$((20000 + $$ % 20000)) EFFERENCE_SLURMD_PORT=$((40001 + $$ % 20000))
cleanup() {
  rc=$?
  # Command substitutions run this trap too (bash 5.2): only the script itself cleans up.
  [ "$BASHPID" = "$$" ] || return 0
  if [ $rc -ne 0 ] && [ $rc -ne 77 ]; then
    for f in "$work"/cluster/log/*; do echo "== $f"; tail -n 20 "$f"; done
  fi
  bash "$src/slurm/local-cluster.sh" stop "$work/cluster" || true
  rm -rf "$work"
}
trap cleanup EXIT
write_job "$work/job.toml" "$src" 400 2
bash "$src/slurm/local-cluster.sh" start "$work/cluster"
export SLURM_CONF=$work/cluster/slurm.conf
cd "$work"
bash "$src/slurm/submit.sh" job.toml cluster-out --data data --bin "$bin"
for _ in $(seq 600); do
  squeue -h 2>/dev/null | grep -q . || break
  sleep 0.5
done
if squeue -h | grep -q .; then echo "FAIL: jobs still queued"; squeue; exit 1; fi
[ -f cluster-out/metrics.csv ] || { echo "FAIL: no merged metrics"; cat cluster-out/slurm/*.log; exit 1; }
"$bin" run job.toml --out local-out --data data --quiet
status=0
for f in metrics.csv analysis/tables/summary.txt exp1/run00/checkpoint.bin exp1/run01/checkpoint.bin; do
  if cmp "local-out/$f" "cluster-out/$f"; then echo "same bytes: $f"; else status=1; fi
done
exit $status
