#!/usr/bin/env bash
# Pre-emption on a real single-node SLURM cluster (slurm/local-cluster.sh): while the 2-task
# train array of slurm/submit.sh runs side by side, task 0 is requeued with
# `scontrol requeue` after its first epoch. It must stop on SIGTERM (exit 75, last complete
# epoch kept), run again with --resume, and the merged results must be the same bytes as an
# uninterrupted local `efference run`.
#   requeue_matches_local.sh SOURCE_DIR EFFERENCE_BINARY
# Exit 77 (skipped) when not root or SLURM is not installed.
set -euo pipefail
src=$1 bin=$2
. "$(dirname "$0")/common.sh"
require_cluster
start_cluster requeue 7
write_job "$work/job.toml" "$src" 400 8
bash "$src/slurm/submit.sh" job.toml cluster-out --data data --bin "$bin"

# Wait for task 0's first checkpoint, seeing both tasks running at once on the way.
side_by_side=0 task=""
for _ in $(seq 1200); do
  running=$(squeue -h -n eff-train -t R -o %i 2>/dev/null || true)
  [ "$(echo "$running" | grep -c _)" -ge 2 ] && side_by_side=1
  task=$(echo "$running" | grep '_0$' || true)
  [ -n "$task" ] && [ -f cluster-out/exp1/run00/checkpoint.bin ] && break
  sleep 0.1
done
[ -n "$task" ] || { echo "FAIL: train task 0 never ran with a checkpoint"; squeue; exit 1; }
t0=$(date +%s)
scontrol requeue "$task"
echo "requeued $task after its first epoch"
# SLURM holds a requeued batch job back for about two minutes (EligibleTime); release it.
for _ in $(seq 100); do
  squeue -h -t PD -o %i 2>/dev/null | grep -qx "$task" && break
  sleep 0.1
done
# Not in the second of the requeue: slurmd revokes the old run's credential with a time of
# whole seconds and refuses a new one issued in that second ("Job credential revoked"; the
# task then fails instead of resuming, seen once under ASan).
sleep 2
scontrol update JobId="$task" StartTime=now || true
for _ in $(seq 1200); do
  squeue -h 2>/dev/null | grep -q . || break
  sleep 0.5
done
if squeue -h | grep -q .; then echo "FAIL: jobs still queued"; squeue; exit 1; fi
echo "all jobs done $(( $(date +%s) - t0 )) s after the requeue"
for t in "${task%_0}_0" "${task%_0}_1"; do
  scontrol show job "$t" | grep -oE "(JobState|Restarts|SubmitTime|EligibleTime|StartTime|EndTime)=[^ ]+" |
    tr '\n' ' '
  echo "($t)"
done
[ "$side_by_side" -eq 1 ] || echo "note: the two train tasks were never seen running at once"
log=$(ls cluster-out/slurm/train-*_0.log)
grep -q "stopped by SIGTERM" "$log" || { echo "FAIL: task 0 did not stop on SIGTERM"; cat "$log"; exit 1; }
grep -q "Restarts=1" <(scontrol show job "$task") ||
  { echo "FAIL: task 0 was not restarted"; scontrol show job "$task"; exit 1; }
[ -f cluster-out/metrics.csv ] || { echo "FAIL: no merged metrics"; exit 1; }
"$bin" run job.toml --out local-out --data data --quiet
status=0
for f in metrics.csv analysis/tables/summary.txt exp1/run00/checkpoint.bin exp1/run01/checkpoint.bin; do
  if cmp "local-out/$f" "cluster-out/$f"; then echo "same bytes: $f"; else status=1; fi
done
exit $status
