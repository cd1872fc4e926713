#!/usr/bin/env bash
# Installs the dependencies, builds everything and runs the whole test suite
# (in the plain build also the installed tree, scripts/test-install.sh, and a
# sweep under a real one-node Slurm against the local sweep,
# scripts/test-slurm.sh: outside ctest, whose suite stays under 2 minutes).
# Usage: bash scripts/test.sh [--sanitize]
#   --sanitize  the sanitizer build instead (build-sanitize/: clang with
#               AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's
#               coverage, the tree scripts/fuzz.sh fuzzes from) and the suite
#               there, without the tests that only run whole studies again
#               (listed below; the plain suite runs them).
# Prints the time of each stage.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
. "$here/scripts/lib/common.sh"
sanitize=0
if [ "${1:-}" = "--sanitize" ]; then
  sanitize=1
elif [ -n "${1:-}" ]; then
  echo "usage: bash scripts/test.sh [--sanitize]" >&2
  exit 2
fi
stage "install-deps" bash "$here/scripts/install-deps.sh"
if [ $sanitize -eq 1 ]; then
  build="$here/build-sanitize"
  stage "configure (sanitizers)" configure_sanitize "$here" "$build"
  sanitizer_environment
  # Under the sanitizers, not: the full default scenario (label slow), and
  # the tests that rerun a whole study to compare its files (byte-identical
  # reruns, runs killed at random moments). They execute no code that the
  # other tests do not, and took 3.0 of the 6.8 minutes the whole suite
  # took under the sanitizers (docs/reliability.md#ci).
  filter=(-LE slow -E "^(KilledRuns|Reproducible|Studies/ReproducibleTwice)\\.")
else
  build="$here/build"
  stage "configure" cmake -S "$here" -B "$build" >/dev/null
  filter=()
fi
stage "build" cmake --build "$build" -j"$(nproc)"
cd "$build"
stage "tests" ctest --output-on-failure -j"$(nproc)" "${filter[@]}"
if [ $sanitize -eq 0 ]; then
  # The installed tree, moved, and examples/cpp built against it.
  stage "install and example" bash "$here/scripts/test-install.sh" "$build"
  stage "a real Slurm" bash "$here/scripts/test-slurm.sh" "$build"
fi
