#!/usr/bin/env bash
# The whole paper on this machine: experiments 1-7 of Table I (jobs/exp1.toml .. exp7.toml,
# 10 runs each at full size, the jobs' default model), then the seven beside the paper's
# published numbers (analysis/paper.toml) with `efference compare`. It ends printing the
# findings tally and the path of the report to open (OUT/compare/report.html).
#
#   bash scripts/reproduce.sh [OUT] [efference run options, e.g. --threads 2 --reps 3]
#
# OUT defaults to out/paper. The experiments share OUT/data: DS1 is generated once, by
# exp. 1, and reused. Kill-safe: every `efference run` is started with --resume, so running
# the script again continues each experiment from its last finished epoch and skips what is
# done. On a cluster: slurm/submit-paper.sh OUT submits the same work.
# Exps. 1, 2 and 3 train alike and differ only in their test set, and so do exps. 4 and 5,
# and 6 and 7: each group is trained once and tested on each of its sets (jobs/exp1+2+3.toml,
# exp4+5.toml, exp6+7.toml, into OUT/exp1+2+3, OUT/exp4+5 and OUT/exp6+7), which saves 10 of
# the 19 exp.-1-sized trainings. SEPARATE=1 trains all seven apart, as Table I lists them
# (jobs/exp1.toml .. exp7.toml); do not mix the two forms in one OUT (compare refuses an
# experiment given twice).
# EXPS="4 5" runs only those experiments (then compares what OUT holds), so a shorter sitting
# can do the paper a few experiments at a time. The whole paper takes about 1 h 13 min on 2
# free cores (docs/reproduction.md).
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
jobs=()
add() { local j; for j in "${jobs[@]}"; do [ "$j" = "$1" ] && return; done; jobs+=("$1"); }
for k in $exps; do
  case ${SEPARATE:-0}$k in
    0[123]) add exp1+2+3 ;;
    0[45]) add exp4+5 ;;
    0[67]) add exp6+7 ;;
    *) add "exp$k" ;;
  esac
done
mkdir -p "$out"
for j in "${jobs[@]}"; do
  echo "== $j (jobs/$j.toml)"
  "$efference" run "jobs/$j.toml" --out "$out/$j" --data "$out/data" --resume "$@"
done
"$efference" compare "$out" --paper analysis/paper.toml --out "$out/compare" > "$out/compare.log" 2>&1 ||
  { cat "$out/compare.log" >&2; exit 1; }
echo "== $(grep -m 1 "^[0-9]* findings: " "$out/compare.log") (all of compare's output: $out/compare.log)"
echo "== report: $out/compare/report.html"
