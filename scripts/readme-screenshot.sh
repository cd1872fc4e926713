#!/usr/bin/env bash
# The README's picture of replay.html (docs/images/replay.png), taken by the
# browser test (tests/browser) on the default run: `mobman navigate` into a
# temporary directory, then the test's checks on its page, which save the
# page at t = 40 s once they passed. The image is replaced only when they
# pass (written next to it, then moved).
# Usage: bash scripts/readme-screenshot.sh BUILD_DIR
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build="${1:?usage: bash scripts/readme-screenshot.sh BUILD_DIR}"
cli="$build/studies/mobman"
[ -x "$cli" ] || { echo "readme-screenshot: no $cli (build first)" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$cli" navigate --quiet --out "$work/run" >/dev/null
MOBMAN_REPLAY_RUN="$work/run" MOBMAN_REPLAY_SCREENSHOT="$work/replay.png" MOBMAN_REPLAY_AT=40 \
  MOBMAN_CLI="$cli" MOBMAN_SOURCE_DIR="$PWD" PYTHONDONTWRITEBYTECODE=1 \
  /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/browser
mv "$work/replay.png" docs/images/replay.png
echo "readme-screenshot: docs/images/replay.png (the default run at t = 40 s)"
