#!/usr/bin/env bash
# Installs what is missing, builds, and runs the default test suite: a Release build with
# -march=${EFFERENCE_ISA:-native}, the nn tests of the portable build (x86-64-v3), then the
# same tests under ASan+UBSan. Long checks carry the ctest label "slow" and run only with
# EFFERENCE_SLOW=1. The Release run includes the format check and clang-tidy over src/
# (ctest labels unit and lint; .clang-format, .clang-tidy).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)
cmake --preset default -DEFFERENCE_ISA="${EFFERENCE_ISA:-native}" >/dev/null
cmake --build --preset default -j "$jobs"
label_args=(-LE "slow|bench")
[ "${EFFERENCE_SLOW:-0}" = 1 ] && label_args=()
echo "== tests (Release)"
(cd build && ctest --output-on-failure -j "$jobs" "${label_args[@]}")
# The build that ships to mixed clusters (--preset portable, x86-64-v3): the nn kernels'
# non-AVX-512 branches. Only the nn test targets are built and run there.
echo "== nn tests (portable, x86-64-v3)"
cmake --preset portable >/dev/null
cmake --build --preset portable -j "$jobs" --target test_nn test_nn_gradcheck
build-portable/tests/nn/test_nn
build-portable/tests/nn/test_nn_gradcheck
if [ "${EFFERENCE_SKIP_ASAN:-0}" != 1 ]; then
  echo "== tests (ASan+UBSan)"
  cmake --preset asan >/dev/null
  cmake --build --preset asan -j "$jobs"
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
     ctest --output-on-failure -j "$jobs" -LE "slow|bench|noasan")
fi
