#!/usr/bin/env bash
# Measures whether the train array of slurm/submit.sh runs its tasks side by side, on a real
# single-node cluster (slurm/local-cluster.sh): the same job's train step once with one task
# alone (--reps 1), then with two tasks of 1 CPU each (--reps 2). On 2 free cores the two
# tasks take about the time of one, not two. Prints each task's start, end and duration (from
# `scontrol show job`, 1 s resolution), the array's span and the ratio span / alone, with the
# machine's load: other work on the cores stretches both. A measurement, not a test: it
# always exits 0 once it has measured (77 when not root or SLURM is missing). Then the same
# two runs without SLURM, one process alone and two at once, for the ratio the load allows.
#   array_timing.sh SOURCE_DIR EFFERENCE_BINARY [EPOCHS] [SAMPLES]   (defaults 20, 1000)
set -euo pipefail
src=$1 bin=$2 epochs=${3:-20} samples=${4:-1000}
. "$(dirname "$0")/common.sh"
require_cluster
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
work=$(mktemp -d /tmp/efference-timing-XXXXXX)
chmod 755 "$work"
export EFFERENCE_SLURMCTLD_PORT=$((20000 + ($$ + 13) % 20000)) EFFERENCE_SLURMD_PORT=$((40001 + ($$ + 13) % 20000))
cleanup() {
  [ "$BASHPID" = "$$" ] || return 0
  bash "$src/slurm/local-cluster.sh" stop "$work/cluster" >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
write_job "$work/job.toml" "$src" $samples $epochs
bash "$src/slurm/local-cluster.sh" start "$work/cluster" >/dev/null
export SLURM_CONF=$work/cluster/slurm.conf
cd "$work"
# The dataset first, outside SLURM: the generate steps below then only reuse it.
"$bin" run job.toml --out gen --data data --stage generate --threads 1 --quiet

wait_idle() {
  for _ in $(seq 3000); do
    squeue -h 2>/dev/null | grep -q . || return 0
    sleep 0.2
  done
  echo "FAIL: jobs still queued"; squeue; exit 1
}
# epoch seconds of a `scontrol show job` time field
field() { date -d "$(scontrol show job "$1" | grep -oE "$2=[^ ]+" | cut -d= -f2)" +%s; }
# Submits the job with --reps $1 into $2 and prints one line per train task.
measure() {
  local reps=$1 out=$2 train t s e
  train=$(bash "$src/slurm/submit.sh" job.toml "$out" --data data --reps "$reps" --bin "$bin" |
    awk '/^train/ { print $2 }')
  wait_idle
  [ -f "$out/metrics.csv" ] || { echo "FAIL: $out has no merged metrics"; cat "$out"/slurm/*.log; exit 1; }
  for ((t = 0; t < reps; t++)); do
    s=$(field "${train}_$t" StartTime) e=$(field "${train}_$t" EndTime)
    echo "$t $s $e"
  done
}
echo "nproc $(nproc); load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "job: $samples samples, $epochs epochs, 1 run per task, 1 CPU per task"
alone=$(measure 1 alone)
read -r _ s0 e0 <<<"$alone"
t_alone=$((e0 - s0))
echo "one task alone:     start $(date -d @"$s0" +%T) end $(date -d @"$e0" +%T)  ${t_alone} s"
both=$(measure 2 both)
first=999999999999 last=0
while read -r t s e; do
  echo "task $t of 2:        start $(date -d @"$s" +%T) end $(date -d @"$e" +%T)  $((e - s)) s"
  ((s < first)) && first=$s
  ((e > last)) && last=$e
done <<<"$both"
span=$((last - first))
echo "two tasks, array span: ${span} s (first start to last end)"
awk -v a="$t_alone" -v b="$span" 'BEGIN { if (a > 0) printf "ratio span / alone: %.2f (1 = side by side, 2 = one after another)\n", b / a }'
# The same without SLURM, as a reference for what the load on the cores allows: one train
# process alone, then two at once.
now() { date +%s.%N; }
local_train() { "$bin" run job.toml --out "$1" --data data --stage train --reps 2 --runs "$2" --threads 1 --quiet 2>/dev/null; }
a=$(now); local_train local-alone 0; b=$(now)
local_train local-both 0 & p0=$!
local_train local-both 1 & p1=$!
wait $p0 $p1; c=$(now)
awk -v a="$a" -v b="$b" -v c="$c" 'BEGIN { printf "without SLURM: one process alone %.1f s, two at once %.1f s, ratio %.2f\n", b - a, c - b, (c - b) / (b - a) }'
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
cmp -s alone/exp1/run00/checkpoint.bin both/exp1/run00/checkpoint.bin &&
  echo "same bytes: run 0's checkpoint alone and beside run 1"
exit 0
