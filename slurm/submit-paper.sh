#!/usr/bin/env bash
# Submits the whole paper, experiments 1-7 of Table I (10 runs each at full size), to SLURM:
# each job as slurm/submit.sh does it (generate, a train array, analyse), then one last step
# that puts the seven beside the paper's numbers
# (`efference compare OUT --paper analysis/paper.toml --out OUT/compare`). The jobs are
# jobs/exp1+2+3.toml, exp4+5 and exp6+7: the experiments of a group train alike and differ
# only in their test set, so each group is trained once and tested on each of its sets (as
# scripts/reproduce.sh).
#
#   slurm/submit-paper.sh OUT [options]
#     --separate   all seven apart, jobs/exp1.toml .. exp7.toml, as Table I lists them
#     every option of slurm/submit.sh (--data, --cpus, --partition, --bin, --set, --samples,
#     --reps, --signal-time) is passed to each job; --data defaults to OUT/data
#
# The experiments share their datasets (DS1 is generated once, by exp. 1): each generate
# step waits for the one before it, and finds the datasets it names already there. Training
# arrays start as soon as their job's datasets exist. Job J's outputs go to OUT/J
# (OUT/exp1+2+3, ...), the comparison to OUT/compare. Prints every job id.
set -euo pipefail
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit "${1:-0}"; }
[ $# -ge 1 ] || usage 2
case $1 in -h|--help) usage 0 ;; esac
out=$1
shift
here=$(cd "$(dirname "$0")" && pwd)
data="$out/data" bin=build/efference cpus=1 partition=""
pass=() jobs=(exp1+2+3 exp4+5 exp6+7)
while [ $# -gt 0 ]; do
  case $1 in
    --separate) jobs=(exp1 exp2 exp3 exp4 exp5 exp6 exp7); shift ;;
    --data) data=$2; shift 2 ;;
    --bin) bin=$2; pass+=("$1" "$2"); shift 2 ;;
    --cpus) cpus=$2; pass+=("$1" "$2"); shift 2 ;;
    --partition) partition=$2; pass+=("$1" "$2"); shift 2 ;;
    --reps|--set|--samples|--signal-time) pass+=("$1" "$2"); shift 2 ;;
    -h|--help) usage 0 ;;
    *) echo "submit-paper.sh: unknown option $1" >&2; usage 2 ;;
  esac
done
[ -x "$bin" ] || { echo "submit-paper.sh: $bin: not an executable (build first, or --bin)" >&2; exit 2; }
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
mkdir -p "$out/slurm"

after=() analyses=()
for j in "${jobs[@]}"; do
  ids=$(bash "$here/submit.sh" "jobs/$j.toml" "$out/$j" --data "$data" "${pass[@]}" "${after[@]}")
  echo "$j: $(echo "$ids" | tr '\n' ';' | sed 's/;$//; s/;/; /g')"
  gen=$(echo "$ids" | sed -n 's/^generate //p')
  analyses+=("$(echo "$ids" | sed -n 's/^analyse //p')")
  after=(--after "$gen")
done
deps=$(IFS=:; echo "${analyses[*]}")
# --kill-on-invalid-dep: a step whose dependency can never be met (a task before it failed)
# is cancelled instead of staying PENDING (DependencyNeverSatisfied) for ever.
sb=(sbatch --parsable --kill-on-invalid-dep=yes --cpus-per-task="$cpus" --chdir="$PWD")
[ -n "$partition" ] && sb+=(--partition="$partition")
compare=$("${sb[@]}" --job-name=eff-compare --dependency=afterok:"$deps" \
  --output="$out/slurm/compare-%j.log" \
  --wrap="$(printf '%q ' "$bin" compare "$out" --paper analysis/paper.toml --out "$out/compare")")
echo "compare $compare"
