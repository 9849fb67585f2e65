#!/usr/bin/env bash
# Fails when a tracked C++ file differs from what .clang-format makes of it.
set -u
cd "$1" || exit 2
bad=0
while IFS= read -r f; do
  clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || { echo "not formatted: $f"; bad=1; }
done < <(git ls-files 'src/*.cpp' 'src/*.hpp' 'tests/*.cpp' 'tests/*.hpp' 2>/dev/null)
exit $bad
