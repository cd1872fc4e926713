#!/usr/bin/env bash
# Fails if a binary loads a GPL library (the product is Apache-2.0):
# SuiteSparse's SPQR, CHOLMOD and UMFPACK (what Debian's libceres pulls in,
# hence the project's own Ceres build), fuzzylite, GSL, readline, or
# Debian's shared libceres itself. OMPL (BSD-3) brings ODE (used under its
# BSD-3 option of the LGPL-2.1+/BSD dual licence), libccd (BSD-3) and Boost
# (BSL-1.0): all permissive.
# Usage: bash scripts/check-licences.sh BINARY...
set -euo pipefail
denied='libspqr|libcholmod|libumfpack|libfuzzylite|libgsl|libreadline|libceres'
status=0
for binary in "$@"; do
  if ! deps="$(ldd "$binary" 2>&1)"; then
    echo "check-licences: ldd failed on $binary: $deps" >&2
    exit 1
  fi
  if hits="$(grep -E "$denied" <<<"$deps")"; then
    echo "check-licences: $binary loads GPL (or Debian's SuiteSparse-linked Ceres) libraries:" >&2
    echo "$hits" >&2
    status=1
  fi
done
[ $status -eq 0 ] && echo "check-licences: $# binaries load no GPL library"
exit $status
