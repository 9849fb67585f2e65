#!/usr/bin/env bash
# A [sweep] job on a real single-node SLURM cluster (slurm/local-cluster.sh) as slurm/submit.sh
# submits it: generate, one train array over the trained variants x runs, analyse (the merges
# and the detection-only variant recounted). Every variant's metrics.csv and summary, and the
# trained variants' checkpoints, must be the same bytes as `efference run` of the sweep locally.
#   sweep_matches_local.sh SOURCE_DIR EFFERENCE_BINARY
# Exit 77 (skipped) when not root or SLURM is not installed: the daemons run as root here.
set -euo pipefail
src=$1 bin=$2
. "$(dirname "$0")/common.sh"
require_cluster
start_cluster slurm 3
write_job "$work/job.toml" "$src" 400 2
# Two trainings (epochs 1 and 2), each with a second threshold recounted from its weights.
printf '\n[sweep]\n"train.epochs" = [1, 2]\n"detect.threshold" = [0.001, 0.01]\n' >> "$work/job.toml"
bash "$src/slurm/submit.sh" job.toml cluster-out --data data --bin "$bin" | tee submit.log
grep -q "array 0-3" submit.log || { echo "FAIL: expected 2 trained variants x 2 runs"; exit 1; }
wait_for_queue
[ -f cluster-out/sweep.csv ] || { echo "FAIL: no sweep.csv"; cat cluster-out/slurm/*.log; exit 1; }
"$bin" run job.toml --out local-out --data data --quiet
status=0
files=(sweep.csv)
for v in epochs=1,threshold=0.001 epochs=1,threshold=0.01 epochs=2,threshold=0.001 epochs=2,threshold=0.01; do
  files+=("$v/metrics.csv" "$v/analysis/tables/summary.txt")
done
for v in epochs=1,threshold=0.001 epochs=2,threshold=0.001; do
  files+=("$v/exp1/run00/checkpoint.bin" "$v/exp1/run01/epochs/p0-e00.bin")
done
for f in "${files[@]}"; do
  if cmp "local-out/$f" "cluster-out/$f"; then echo "same bytes: $f"; else status=1; fi
done
exit $status
