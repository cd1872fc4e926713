#!/usr/bin/env bash
# Builds the API reference of the public headers with Doxygen (docs/Doxyfile)
# into OUT/html (default build/api/html) and fails on any Doxygen warning
# (a broken reference, wrong markup, a parameter that does not exist). It
# also counts the public entities that have no documentation comment of
# their own and fails if there are more than the budget below: the budget
# only goes down (lower it when you document more; docs/library.md).
# Usage: bash scripts/api-docs.sh [OUT]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
# Entities without a comment of their own, counted at the commit that set it.
budget=426
out="${1:-$here/build/api}"
command -v doxygen >/dev/null || {
  echo "api-docs: doxygen is not installed (bash scripts/install-deps.sh installs it)" >&2
  exit 2
}
mkdir -p "$out"
work="$(mktemp -d "${TMPDIR:-/tmp}/mobman-api.XXXXXX")"
trap 'rm -rf "$work"' EXIT

# The reference, every warning an error (WARN_AS_ERROR = FAIL_ON_WARNINGS).
if ! { cat docs/Doxyfile; echo "OUTPUT_DIRECTORY = $out"; echo "WARN_LOGFILE = $work/warnings.log"; } |
  doxygen - >"$work/doxygen.log" 2>&1 || [ -s "$work/warnings.log" ]; then
  cat "$work/doxygen.log" "$work/warnings.log" >&2
  echo "api-docs: doxygen reported the warnings above (docs/Doxyfile: warnings are errors)" >&2
  exit 1
fi

# The count: the same input without EXTRACT_ALL, where doxygen names what
# has no documentation.
{
  cat docs/Doxyfile
  echo "EXTRACT_ALL = NO"
  echo "WARN_IF_UNDOCUMENTED = YES"
  echo "WARN_AS_ERROR = NO"
  echo "GENERATE_HTML = NO"
  echo "OUTPUT_DIRECTORY = $work/count"
  echo "WARN_LOGFILE = $work/undocumented.log"
} | doxygen - >/dev/null 2>&1
grep "is not documented" "$work/undocumented.log" | sort -u >"$work/undocumented.txt" || true
count=$(wc -l <"$work/undocumented.txt")
if [ "$count" -gt "$budget" ]; then
  echo "api-docs: $count public entities have no documentation comment, the budget is $budget;" \
    "document the new ones (the first 20 of all):" >&2
  head -n 20 "$work/undocumented.txt" | sed "s|$here/||" >&2
  exit 1
fi
echo "api-docs: $out/html/index.html; no warnings; $count public entities without a" \
  "documentation comment (budget $budget$([ "$count" -lt "$budget" ] && echo ": lower it to $count"))"
