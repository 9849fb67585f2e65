#!/usr/bin/env bash
# Runs clang-tidy with the repository's .clang-tidy over every src/ translation unit of a
# build's compile_commands.json; fails when it reports anything. Usage: SOURCE_DIR BUILD_DIR.
# EFFERENCE_TIDY_JOBS sets the parallel runs (default: all cores).
set -u
src=$(cd "$1" && pwd) || exit 2
db="$2/compile_commands.json"
command -v clang-tidy >/dev/null || { echo "clang-tidy is not installed (scripts/install-deps.sh)"; exit 2; }
[ -f "$db" ] || { echo "no $db (configure with CMAKE_EXPORT_COMPILE_COMMANDS)"; exit 2; }
# CMake writes one "file": entry per line.
files=$(sed -n 's/^ *"file": "\(.*\)",\{0,1\}$/\1/p' "$db" |
  awk -v p="$src/src/" 'index($0, p) == 1 && /\.cpp$/' | sort -u)
[ -n "$files" ] || { echo "no src/ files in $db"; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# One log per file, printed only when clang-tidy fails (WarningsAsErrors makes every finding
# a failure); "N warnings generated" lines count the ones suppressed in other headers.
# -Wno-unknown-warning-option: the GCC-only warnings that some files silence by pragma.
echo "$files" | xargs -P "${EFFERENCE_TIDY_JOBS:-$(nproc)}" -I{} sh -c \
  'log="$1/$(echo "$2" | tr / _).log"; clang-tidy -p "$3" --quiet --extra-arg=-Wno-unknown-warning-option "$2" >"$log" 2>&1 || mv "$log" "$log.failed"' \
  _ "$out" {} "$2"
bad=0
for f in "$out"/*.failed; do
  [ -e "$f" ] || continue
  grep -v "warnings\? generated\.$" "$f"
  bad=1
done
echo "clang-tidy: $(echo "$files" | wc -l) files, $(ls "$out" | grep -c failed) with findings"
exit $bad
