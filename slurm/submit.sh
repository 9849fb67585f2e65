#!/usr/bin/env bash
# Submits one experiment job to SLURM as three chained steps, each `efference run` with a
# --stage: generate the datasets (one task), train the runs (a job array, one run per
# task, --resume so a requeued or resubmitted task continues from its checkpoint), then merge
# and analyse (one task). The merged OUT/metrics.csv is the same bytes as a local
# `efference run JOB --out OUT` with the same binary.
#
#   slurm/submit.sh JOB.toml OUT [options]
#     --data DIR        datasets folder, shared by the nodes (default data)
#     --reps N          runs (default: the job's [run] reps)
#     --cpus C          cores per task (default 1)
#     --partition P     SLURM partition (default: the cluster's default)
#     --bin PATH        efference binary (default build/efference); build it with
#                       `cmake --preset portable` when the nodes' CPUs differ
#     --set KEY=VALUE   passed to every step (repeatable)
#     --samples N       passed to every step
#     --signal-time S   seconds before a train task's time limit that it gets SIGTERM
#                       (default 120: enough to finish the step at hand)
#     --after ID        start the generate step only after job ID succeeded (jobs that
#                       share datasets: slurm/submit-paper.sh chains their generate steps)
# Prints the three job ids. Logs: OUT/slurm/<step>-<job>[_<task>].log.
#
# A job with a [sweep] table (src/experiment/sweep.hpp): the train array covers every trained
# variant x run (task i: variant i / reps, run i % reps, OUT/<variant>/); the analyse step
# merges them and recounts the detection-only variants from their parents' weights. The
# outputs are the bytes of a local `efference run JOB --out OUT`.
#
# Pre-emption: train tasks are submitted with --requeue and --signal=B:TERM@S. On SIGTERM
# (pre-emption, scontrol requeue, or S seconds before the time limit) efference keeps the
# last complete epoch and exits 75; a task that exits 75 requeues itself, and the requeued
# task continues with --resume.
set -euo pipefail
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit "${1:-0}"; }
[ $# -ge 2 ] || usage 2
job=$1 out=$2
shift 2
data=data reps="" cpus=1 partition="" bin=build/efference signal_time=120 after=""
extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --data) data=$2; shift 2 ;;
    --reps) reps=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --partition) partition=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --signal-time) signal_time=$2; shift 2 ;;
    --after) after=$2; shift 2 ;;
    --set|--samples) extra+=("$1" "$2"); shift 2 ;;
    -h|--help) usage 0 ;;
    *) echo "submit.sh: unknown option $1" >&2; usage 2 ;;
  esac
done
[ -f "$job" ] || { echo "submit.sh: $job: no such job file" >&2; exit 2; }
[ -x "$bin" ] || { echo "submit.sh: $bin: not an executable (build first, or --bin)" >&2; exit 2; }
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
if [ -z "$reps" ]; then
  reps=$(sed -n 's/^[[:space:]]*reps[[:space:]]*=[[:space:]]*\([0-9][0-9]*\).*/\1/p' "$job" | head -n 1)
  reps=${reps:-10}
fi
# A sweep's trained variants, in its order (none for a job without [sweep]).
trained=()
if grep -q '^[[:space:]]*\[sweep\]' "$job"; then
  while IFS=$'\t' read -r name kind _; do
    [ "$kind" = trained ] && trained+=("$name")
  done < <("$bin" run "$job" --list-variants "${extra[@]}")
fi
mkdir -p "$out/slurm"
common=("$job" --out "$out" --data "$data" --threads "$cpus" --reps "$reps" "${extra[@]}")
quoted=$(printf '%q ' "$bin" run "${common[@]}")
# --kill-on-invalid-dep: a step whose dependency can never be met (a task before it failed)
# is cancelled instead of staying PENDING (DependencyNeverSatisfied) for ever.
sb=(sbatch --parsable --kill-on-invalid-dep=yes --cpus-per-task="$cpus" --chdir="$PWD")
[ -n "$partition" ] && sb+=(--partition="$partition")

gen_dep=()
[ -n "$after" ] && gen_dep=(--dependency=afterok:"$after")
gen=$("${sb[@]}" "${gen_dep[@]}" --job-name=eff-generate --output="$out/slurm/generate-%j.log" \
  --wrap="$quoted --stage generate")
# The batch shell gets the signal (B:) and passes it on; efference's exit 75 means "stopped
# at an epoch boundary, run me again".
# sbatch --wrap runs /bin/sh: the variants are its positional parameters.
tasks=$reps task="$quoted --stage train --resume --runs \$SLURM_ARRAY_TASK_ID"
if [ ${#trained[@]} -gt 0 ]; then
  tasks=$((${#trained[@]} * reps))
  task="set -- $(printf '%q ' "${trained[@]}")
shift \$((SLURM_ARRAY_TASK_ID / $reps))
$quoted --stage train --resume --variant \"\$1\" --runs \$((SLURM_ARRAY_TASK_ID % $reps))"
fi
train_cmd="$task & pid=\$!
trap 'kill -TERM \$pid 2>/dev/null' TERM
wait \$pid; rc=\$?
while kill -0 \$pid 2>/dev/null; do wait \$pid; rc=\$?; done
if [ \$rc -eq 75 ]; then scontrol requeue \$SLURM_JOB_ID || true; fi
exit \$rc"
train=$("${sb[@]}" --job-name=eff-train --dependency=afterok:"$gen" --array=0-$((tasks - 1)) \
  --requeue --signal=B:TERM@"$signal_time" --output="$out/slurm/train-%A_%a.log" \
  --open-mode=append --wrap="$train_cmd")
analyse=$("${sb[@]}" --job-name=eff-analyse --dependency=afterok:"$train" \
  --output="$out/slurm/analyse-%j.log" --wrap="$quoted --stage analyse")
echo "generate $gen"
echo "train $train (array 0-$((tasks - 1)))"
echo "analyse $analyse"
