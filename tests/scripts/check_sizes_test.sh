#!/usr/bin/env bash
# scripts/check-sizes.py finds what it must: a function of 101 lines, a
# lambda of 31 and a file of 701 in a folder, and nothing in one within the
# limits (its negative control); strings and comments with braces do not
# confuse it.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir "$dir/ok" "$dir/big"
body() { for ((i = 0; i < $1; ++i)); do echo "  x += $i;  // a { brace in a comment"; done; }
{
  echo 'int Small(int x) {'
  body 97
  echo '  return x;'
  echo '}'
  echo 'auto f = [](int x) { const char* s = "}}}"; return x; };'
} > "$dir/ok/a.cc"
{
  echo 'int Big(int x) {'
  body 98
  echo '  return x;'
  echo '}'
  echo 'void G() {'
  echo '  auto l = [&](int x) {'
  body 28
  echo '    return x;'
  echo '  };'
  echo '}'
} > "$dir/big/b.cc"
for ((i = 0; i < 701; ++i)); do echo "// line $i"; done > "$dir/big/c.h"
/usr/bin/python3 "$here/scripts/check-sizes.py" "$dir/ok"
if out=$(/usr/bin/python3 "$here/scripts/check-sizes.py" "$dir/big" 2>&1); then
  echo "check-sizes passed a folder with breaches" >&2
  exit 1
fi
for expect in "b.cc:1: function is 101 lines" "b.cc:103: lambda is 31 lines" "c.h:1: file is 701 lines"; do
  grep -q "$expect" <<< "$out" || { echo "missing: $expect in: $out" >&2; exit 1; }
done
echo "check-sizes: finds each breach and passes the folder within the limits"
