#!/usr/bin/env bash
# Installs the dependencies, builds mobman and runs its main job.
# Usage: bash scripts/run.sh [arguments for `mobman navigate`]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/install-deps.sh"
cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$here/build" -j"$(nproc)" --target mobman
"$here/build/studies/mobman" navigate "$@"
