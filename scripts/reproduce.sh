#!/usr/bin/env bash
# The whole paper on this machine: experiments 1-7 of Table I (jobs/exp1.toml .. exp7.toml,
# 10 runs each at full size, the jobs' default model), then the seven beside the paper's
# published numbers (analysis/paper.toml) with `efference compare`.
#
#   bash scripts/reproduce.sh [OUT] [efference run options, e.g. --threads 2 --reps 3]
#
# OUT defaults to out/paper. The experiments share OUT/data: DS1 is generated once, by
# exp. 1, and reused. Kill-safe: every `efference run` is started with --resume, so running
# the script again continues each experiment from its last finished epoch and skips what is
# done. On a cluster: slurm/submit-paper.sh OUT submits the same work.
# EXPS="4 5" runs only those experiments (then compares what OUT holds): the whole paper
# takes about 4 hours on 2 cores, so a shorter sitting can do it a few experiments at a time.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/paper}
[ $# -gt 0 ] && shift
case $out in -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;; esac
efference=${EFFERENCE:-build/efference}
[ -x "$efference" ] || cmake --build --preset default --target efference
exps=${EXPS:-1 2 3 4 5 6 7}
for k in $exps; do
  case $k in
    [1-7]) ;;
    *) echo "reproduce.sh: EXPS: expected experiment numbers 1-7, got '$k'" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
for k in $exps; do
  echo "== experiment $k of 7"
  "$efference" run "jobs/exp$k.toml" --out "$out/exp$k" --data "$out/data" --resume "$@"
done
"$efference" compare "$out" --paper analysis/paper.toml --out "$out/compare"
echo "== the paper beside ours: $out/compare/compare.md"
