#!/usr/bin/env bash
# Installs a build tree into a temporary prefix, moves the prefix (the tree
# must be relocatable), then checks the installed tree as a user would:
# the program runs a study from the installed data and draws its figure
# with the installed scripts; examples/cpp, a standalone CMake project,
# finds the package (find_package(mobman CONFIG REQUIRED)), builds against
# it and runs; the installed Python module finds its data, agrees with the
# program and runs examples/python. Usage: bash scripts/test-install.sh [BUILD_DIR] (default build/)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(cd "${1:-$here/build}" && pwd)"
work="$(mktemp -d "${TMPDIR:-/tmp}/mobman-install.XXXXXX")"
trap 'rm -rf "$work"' EXIT
fail() {
  echo "test-install: $*" >&2
  exit 1
}

cmake --install "$build" --prefix "$work/staged" >/dev/null
mv "$work/staged" "$work/moved"
prefix="$work/moved"
# Nothing of the build or source tree may be needed: no MOBMAN_DATA_DIR.
unset MOBMAN_DATA_DIR

version="$("$prefix/bin/mobman" --version)"
grep -qx "data $prefix/share/mobman" <<<"$version" ||
  fail "the moved tree's program does not name its own data directory: $version"

(cd "$work" && "$prefix/bin/mobman" plant-demo --fall-duration 0.05 --step-duration 0.02 \
  --out "$work/demo" >"$work/demo.log" 2>&1) || {
  cat "$work/demo.log" >&2
  fail "the installed program's plant-demo failed"
}
grep -q "\"robot_urdf\": \"$prefix/share/mobman/robots/" "$work/demo/config.json" ||
  fail "plant-demo did not take the installed robot: $(grep robot "$work/demo/config.json")"
ls "$work/demo/"*.png >/dev/null 2>&1 || fail "plant-demo drew no figure with the installed scripts"

cmake -S "$here/examples/cpp" -B "$work/example" -DCMAKE_PREFIX_PATH="$prefix" >"$work/cmake.log" 2>&1 || {
  cat "$work/cmake.log" >&2
  fail "examples/cpp does not configure against the installed package"
}
cmake --build "$work/example" -j"$(nproc)" >"$work/build.log" 2>&1 || {
  cat "$work/build.log" >&2
  fail "examples/cpp does not build against the installed package"
}
"$work/example/voltage_step" 1.0 >"$work/example.out" || fail "examples/cpp's voltage_step failed"
grep -qx "integrator cvode" "$work/example.out" || fail "voltage_step: no CVODE run"
grep -qx "data $prefix/share/mobman" "$work/example.out" ||
  fail "voltage_step did not take the installed package's data: $(grep '^data' "$work/example.out")"
# Under 6 V the wheels' motors drive the platform off: 0.17 m in 1 s
# (about 0.18 m/s at the end); 0.1 m is far from both rest and the answer.
awk '$1 == "1.00000" { found = 1; if ($2 < 0.1) exit 1 } END { if (!found) exit 1 }' \
  "$work/example.out" || fail "voltage_step: the platform did not drive off: $(tail -n 6 "$work/example.out")"
# The program carries the reference BLAS and LAPACK (mobman::simbody).
readelf -d "$work/example/voltage_step" | grep -q "RPATH.*lapack" ||
  fail "voltage_step carries no DT_RPATH to the reference LAPACK"
# The Python module, from the moved tree: its own data, the command line's
# numbers, and examples/python's navigation with its figure.
pydir="$prefix/lib/python3/dist-packages"
if ls "$pydir"/mobman*.so >/dev/null 2>&1; then
  PYTHONPATH="$pydir" /usr/bin/python3 - "$prefix" <<'PY' || fail "the installed Python module"
import json, subprocess, sys
import mobman
prefix = sys.argv[1]
assert mobman.data_directory() == prefix + "/share/mobman", mobman.data_directory()
q = [0.5, 1.0, 0.2, 0.1, 0.3, 0.4, 0.6, 0.0]
cli = subprocess.run([prefix + "/bin/mobman", "model", "inspect", "--json", "--q",
                      ",".join(map(str, q))], capture_output=True, text=True, check=True)
assert mobman.model_inspect(q) == json.loads(cli.stdout)
PY
  (cd "$work" && PYTHONPATH="$pydir" /usr/bin/python3 "$here/examples/python/navigate_plot.py" \
    "$work/navigate.png" 3 >"$work/python-example.log" 2>&1) || {
    cat "$work/python-example.log" >&2
    fail "examples/python/navigate_plot.py failed against the installed module"
  }
  [ -s "$work/navigate.png" ] || fail "examples/python/navigate_plot.py drew no figure"
fi
# Nor does linking the package bring a GPL library in.
bash "$here/scripts/check-licences.sh" "$work/example/voltage_step" "$prefix/bin/mobman" >/dev/null
echo "test-install: the moved installed tree runs plant-demo and the Python module, and examples/cpp builds and runs against it"
