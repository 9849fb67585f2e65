#!/usr/bin/env bash
# slurm/submit-paper.sh against a stand-in sbatch that records its arguments: one call
# submits experiments 1-7 (generate, train array, analyse each job: three jobs, or seven
# with --separate) and the comparison, the
# generate steps chained so that the shared datasets are made once, the comparison after
# every analyse step. No cluster needed.
#   paper_submits_all.sh SOURCE_DIR EFFERENCE_BINARY
# No pipefail: `grep | grep -q` may end the first grep with SIGPIPE when it matches early.
set -eu
src=$1 bin=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/bin"
cat > "$tmp/bin/sbatch" <<'SB'
#!/usr/bin/env bash
# Prints the next job id and logs one line per call: id, then the arguments.
n=$(( $(wc -l < "$SBATCH_LOG" 2>/dev/null || echo 0) + 100 ))
printf '%s' "$n" >> "$SBATCH_LOG"
for a in "$@"; do printf ' %q' "$a" >> "$SBATCH_LOG"; done
echo >> "$SBATCH_LOG"
echo "$n"
SB
chmod +x "$tmp/bin/sbatch"
export SBATCH_LOG=$tmp/sbatch.log
cd "$src"
# One form of the paper: submit-paper.sh's options, then the jobs it must submit.
check() {
  local opts=$1 jobs=($2) n
  n=${#jobs[@]}
  : > "$SBATCH_LOG"
  rm -rf "$tmp/out"
  PATH="$tmp/bin:$PATH" bash slurm/submit-paper.sh "$tmp/out" --bin "$bin" $opts > "$tmp/ids"
  [ "$(wc -l < "$SBATCH_LOG")" -eq $((3 * n + 1)) ] ||
    fail "expected $((3 * n + 1)) submissions ($n x 3 + compare)"
  for j in "${jobs[@]}"; do
    grep -q "^$j: generate [0-9]*; train [0-9]* (array 0-9); analyse [0-9]*$" "$tmp/ids" ||
      fail "$j's three ids not printed"
    grep "eff-train" "$SBATCH_LOG" | grep -q "jobs/$j.toml" || fail "no train array for $j"
  done
  # Generate steps: the first without a dependency, each later one after the one before.
  mapfile -t gens < <(grep -- "--job-name=eff-generate" "$SBATCH_LOG" | cut -d' ' -f1)
  [ "${#gens[@]}" -eq "$n" ] || fail "expected $n generate steps"
  grep -- "--job-name=eff-generate" "$SBATCH_LOG" | head -n 1 | grep -q -- "--dependency" &&
    fail "the first generate step waits for something"
  for ((i = 1; i < n; i++)); do
    grep "^${gens[$i]} " "$SBATCH_LOG" | grep -q -- "--dependency=afterok:${gens[$((i - 1))]} " ||
      fail "generate ${gens[$i]} does not wait for ${gens[$((i - 1))]}"
  done
  # All share one datasets folder.
  [ "$(grep -c -- "$tmp/out/data" "$SBATCH_LOG")" -eq $((3 * n)) ] || fail "not every step uses OUT/data"
  # The comparison waits for every analyse step.
  mapfile -t analyses < <(grep -- "--job-name=eff-analyse" "$SBATCH_LOG" | cut -d' ' -f1)
  want=$(IFS=:; echo "${analyses[*]}")
  grep -- "--job-name=eff-compare" "$SBATCH_LOG" | grep -q -- "--dependency=afterok:$want " ||
    fail "compare does not wait for all analyses ($want)"
  grep -- "--job-name=eff-compare" "$SBATCH_LOG" | grep -q "compare.*analysis/paper.toml" ||
    fail "compare step does not run efference compare against analysis/paper.toml"
}
fail() { echo "paper_submits_all: $*" >&2; cat "$tmp/ids" >&2; cat "$SBATCH_LOG" >&2; exit 1; }
check "" "exp1+2+3 exp4+5 exp6+7"
check --separate "exp1 exp2 exp3 exp4 exp5 exp6 exp7"
echo "paper_submits_all: 10 submissions (exps. 1+2+3, 4+5 and 6+7 each trained once), 22 with --separate;" \
  "generate chained, compare after every analysis"
