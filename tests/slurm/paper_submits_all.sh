#!/usr/bin/env bash
# slurm/submit-paper.sh against a stand-in sbatch that records its arguments: one call
# submits experiments 1-7 (generate, train array, analyse each) and the comparison, the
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
: > "$SBATCH_LOG"
cd "$src"
PATH="$tmp/bin:$PATH" bash slurm/submit-paper.sh "$tmp/out" --bin "$bin" > "$tmp/ids"
fail() { echo "paper_submits_all: $*" >&2; cat "$tmp/ids" >&2; cat "$SBATCH_LOG" >&2; exit 1; }
[ "$(wc -l < "$SBATCH_LOG")" -eq 22 ] || fail "expected 22 submissions (7 x 3 + compare)"
for k in 1 2 3 4 5 6 7; do
  grep -q "^exp$k: generate [0-9]*; train [0-9]* (array 0-9); analyse [0-9]*$" "$tmp/ids" ||
    fail "exp$k's three ids not printed"
  grep "eff-train" "$SBATCH_LOG" | grep -q "jobs/exp$k.toml" || fail "no train array for exp$k"
done
# Generate steps: the first without a dependency, each later one after the one before.
mapfile -t gens < <(grep -- "--job-name=eff-generate" "$SBATCH_LOG" | cut -d' ' -f1)
[ "${#gens[@]}" -eq 7 ] || fail "expected 7 generate steps"
grep -- "--job-name=eff-generate" "$SBATCH_LOG" | head -n 1 | grep -q -- "--dependency" &&
  fail "the first generate step waits for something"
for i in 1 2 3 4 5 6; do
  grep "^${gens[$i]} " "$SBATCH_LOG" | grep -q -- "--dependency=afterok:${gens[$((i - 1))]} " ||
    fail "generate ${gens[$i]} does not wait for ${gens[$((i - 1))]}"
done
# All seven share one datasets folder.
[ "$(grep -c -- "$tmp/out/data" "$SBATCH_LOG")" -eq 21 ] || fail "not every step uses OUT/data"
# The comparison waits for every analyse step.
mapfile -t analyses < <(grep -- "--job-name=eff-analyse" "$SBATCH_LOG" | cut -d' ' -f1)
want=$(IFS=:; echo "${analyses[*]}")
grep -- "--job-name=eff-compare" "$SBATCH_LOG" | grep -q -- "--dependency=afterok:$want " ||
  fail "compare does not wait for all analyses ($want)"
grep -- "--job-name=eff-compare" "$SBATCH_LOG" | grep -q "compare.*analysis/paper.toml" ||
  fail "compare step does not run efference compare against analysis/paper.toml"
echo "paper_submits_all: 22 submissions, generate chained, compare after all 7 analyses"
