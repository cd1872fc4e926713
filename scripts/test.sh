#!/usr/bin/env bash
# Installs the dependencies, builds everything and runs the whole test suite.
# Usage: bash scripts/test.sh [--sanitize]
#   --sanitize  build in build-sanitize/ with AddressSanitizer and
#               UndefinedBehaviorSanitizer and run the suite there.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"
extra=()
if [ "${1:-}" = "--sanitize" ]; then
  build="$here/build-sanitize"
  extra=(-DMOBMAN_SANITIZE=ON -DMOBMAN_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo)
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
elif [ -n "${1:-}" ]; then
  echo "usage: bash scripts/test.sh [--sanitize]" >&2
  exit 2
fi
bash "$here/scripts/install-deps.sh"
cmake -S "$here" -B "$build" "${extra[@]}" >/dev/null
cmake --build "$build" -j"$(nproc)"
cd "$build"
ctest --output-on-failure -j"$(nproc)"
