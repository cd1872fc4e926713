#!/usr/bin/env bash
# The dependency guard (scripts/check-deps.py) on the real build tree and on
# copies of install-deps' package list with one package left out: it passes
# on the real list and names the package each copy lacks.
# Usage: bash tests/scripts/check_deps_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src="$1"
build="$2"
guard=("/usr/bin/python3" "$src/scripts/check-deps.py")
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail=0

expect_pass() {  # description, guard arguments...
  local what="$1"
  shift
  if ! "${guard[@]}" "$@" >"$work/out" 2>&1; then
    echo "FAIL: $what: the guard failed on the real package list:"
    cat "$work/out"
    fail=1
  else
    echo "ok: $what: $(tail -1 "$work/out")"
  fi
}

expect_named() {  # package left out, guard arguments...
  local left_out="$1"
  shift
  bash "$src/scripts/install-deps.sh" --print-packages | grep -vx "$left_out" >"$work/list"
  if [ "$(wc -l <"$work/list")" -ne "$(($(bash "$src/scripts/install-deps.sh" --print-packages | wc -l) - 1))" ]; then
    echo "FAIL: $left_out is not in install-deps' list"
    fail=1
    return
  fi
  local status=0
  "${guard[@]}" --packages "$work/list" "$@" >"$work/out" 2>&1 || status=$?
  if [ "$status" -ne 1 ] || ! grep -Eq "^  $left_out: " "$work/out"; then
    echo "FAIL: without $left_out the guard exited $status and did not name it:"
    cat "$work/out"
    fail=1
  else
    echo "ok: without $left_out: $(grep -E "^  $left_out: " "$work/out")"
  fi
}

# The real tree, once: its dependency list (every file the build used and
# why) is saved, and the lists with one package left out are checked
# against it.
expect_pass "build tree, plot scripts and tools" --build "$build" \
  --python-scripts "$src/studies/scripts" --python-scripts "$src/studies/benchmark" \
  --python-scripts "$src/tests/browser" --tools --save-used "$work/used"
# The package the Quick start lacked on a fresh Debian 12 (GTest::gmock).
expect_named libgmock-dev --files "$work/used"
# A header-only library the build compiles against.
expect_named libcli11-dev --files "$work/used"
# A module the figures import.
expect_named python3-matplotlib --files "$work/used"
# A tool CI runs.
expect_named clang-format --files "$work/used"
# The module the browser test drives Chromium with.
expect_named python3-selenium --files "$work/used"

# A file that no package installed (as a library installed by hand would
# be): /etc/hostname exists on every Debian system and no package owns it.
if [ -f /etc/hostname ] && ! dpkg -S /etc/hostname >/dev/null 2>&1; then
  printf '/etc/hostname\n' >"$work/files"
  status=0
  "${guard[@]}" --files "$work/files" >"$work/out" 2>&1 || status=$?
  if [ "$status" -ne 1 ] || ! grep -q "^  /etc/hostname " "$work/out"; then
    echo "FAIL: a file from no package: the guard exited $status and did not name it:"
    cat "$work/out"
    fail=1
  else
    echo "ok: a file from no package: $(grep "^  /etc/hostname " "$work/out")"
  fi
fi
exit $fail
