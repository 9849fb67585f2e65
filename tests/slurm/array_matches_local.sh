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
start_cluster slurm 0
write_job "$work/job.toml" "$src" 400 2
bash "$src/slurm/submit.sh" job.toml cluster-out --data data --bin "$bin"
wait_for_queue
[ -f cluster-out/metrics.csv ] || { echo "FAIL: no merged metrics"; cat cluster-out/slurm/*.log; exit 1; }
"$bin" run job.toml --out local-out --data data --quiet
status=0
for f in metrics.csv analysis/tables/summary.txt exp1/run00/checkpoint.bin exp1/run01/checkpoint.bin; do
  if cmp "local-out/$f" "cluster-out/$f"; then echo "same bytes: $f"; else status=1; fi
done
exit $status
