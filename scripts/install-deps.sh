#!/usr/bin/env bash
# Installs mobman's build and run dependencies from Debian's archive.
# Idempotent: only packages that are not installed yet are fetched, and
# Ceres is built only once.
#
# Ceres: Debian's libceres links SuiteSparse's SPQR and CHOLMOD (GPL-2+
# parts), which must not be linked into the Apache-2.0 product. This script
# therefore builds Debian's own Ceres source (the same 2.1.0 as libceres-dev,
# fetched with `apt-get source` through deb-src entries derived from the apt
# sources this machine already has, in a private apt state directory that
# leaves the system's configuration alone, and checked against its SHA-256) without
# SuiteSparse, CXSparse, Eigen's LGPL sparse code, LAPACK, glog and gflags,
# as a static library in $MOBMAN_DEPS_PREFIX (default /opt/mobman-deps).
# About 3 minutes on 2 cores, once per machine.
# Usage: sudo scripts/install-deps.sh   (or as root)
#        scripts/install-deps.sh --print-packages   (the list, for scripts/check-deps.py)
set -euo pipefail

# clang, libclang-rt-14-dev and llvm: the sanitizer and fuzzing build (CMake
# archives clang's objects with llvm-ar; llvm-symbolizer gives the
# sanitizers' reports their source lines). slurmctld, slurmd, slurm-client and
# munge: the one-node cluster on which scripts/test-slurm.sh runs
# scripts/slurm-sweep.sh (tools only; nothing of Slurm is linked). libjs-three:
# three.js (MIT), which replay.html inlines. chromium, chromium-driver and
# python3-selenium: the browser the suite opens replay.html in (tests/browser).
packages=(
  build-essential cmake pkg-config clang-format xz-utils ca-certificates
  doxygen
  clang libclang-rt-14-dev llvm
  libsimbody-dev
  libsundials-dev
  libeigen3-dev
  liburdfdom-dev
  libyaml-cpp-dev
  libcli11-dev
  libtinyxml-dev
  nlohmann-json3-dev
  libgtest-dev libgmock-dev googletest
  libbenchmark-dev
  libompl-dev
  libblas3 liblapack3
  python3 python3-matplotlib python3-numpy python3-pil
  python3-dev pybind11-dev python3-pytest
  python3-rosbag python3-sensor-msgs
  slurmctld slurmd slurm-client munge
  libjs-three
  chromium chromium-driver python3-selenium
)

if [ "${1:-}" = "--print-packages" ]; then
  printf '%s\n' "${packages[@]}"
  exit 0
elif [ -n "${1:-}" ]; then
  echo "usage: scripts/install-deps.sh [--print-packages]" >&2
  exit 2
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Downloads the source package ceres-solver=$2 into $1 with apt-get source:
# the deb lines of /etc/apt/sources.list and sources.list.d/*.list and the
# deb822 stanzas of sources.list.d/*.sources, as deb-src, in a private apt
# configuration and state under $1 (the system's lists are not touched).
# apt checks the files against the signed Sources index.
fetch_ceres_source() {
  local work="$1" source_version="$2" apt="$1/apt"
  mkdir -p "$apt/lists/partial" "$apt/parts"
  : >"$apt/sources.list"
  local f
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] && sed -n 's/^[[:space:]]*deb[[:space:]]/deb-src /p' "$f" >>"$apt/sources.list"
  done
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] && awk -f "$(dirname "${BASH_SOURCE[0]}")/lib/deb-src.awk" "$f" \
      >"$apt/parts/$(basename "$f")"
  done
  local opts=(-o "Dir::Etc::SourceList=$apt/sources.list" -o "Dir::Etc::SourceParts=$apt/parts"
    -o "Dir::State::Lists=$apt/lists" -o "APT::Sandbox::User=root")
  # A configured archive without sources makes update complain; what counts
  # is whether the source package is then found.
  apt-get "${opts[@]}" update >"$work/apt-update.log" 2>&1 || true
  if ! (cd "$work" && apt-get "${opts[@]}" source --download-only \
    "ceres-solver=$source_version") >"$work/apt-source.log" 2>&1; then
    tail -20 "$work/apt-update.log" "$work/apt-source.log" >&2
    echo "install-deps: apt-get source ceres-solver=$source_version failed: does this" \
      "machine's apt configuration reach a Debian 12 archive?" >&2
    exit 1
  fi
}

install_ceres() {
  local version=2.1.0
  local source_version="${version}+really${version}+dfsg-1"  # Debian 12's
  local tarball="ceres-solver_${version}+really${version}+dfsg.orig.tar.xz"
  local sha256=acd5774187a8ea92bdf9e6d1faeb22c00bf30b1ad226ef6e2ade8b7636bbc336
  local prefix="${MOBMAN_DEPS_PREFIX:-/opt/mobman-deps}/ceres-${version}"
  # miniglog at level -1: warnings, errors and fatal checks, no INFO/VLOG.
  local options=(-DCMAKE_BUILD_TYPE=Release -DCMAKE_POSITION_INDEPENDENT_CODE=ON
    -DBUILD_SHARED_LIBS=OFF -DSUITESPARSE=OFF -DCXSPARSE=OFF -DEIGENSPARSE=OFF
    -DLAPACK=OFF -DCUDA=OFF -DMINIGLOG=ON -DMINIGLOG_MAX_LOG_LEVEL=-1 -DGFLAGS=OFF
    -DSCHUR_SPECIALIZATIONS=OFF -DBUILD_TESTING=OFF -DBUILD_EXAMPLES=OFF
    -DBUILD_BENCHMARKS=OFF -DPROVIDE_UNINSTALL_TARGET=OFF)
  local stamp="$sha256 ${options[*]}"
  if [ -f "$prefix/.mobman-complete" ] && [ "$(cat "$prefix/.mobman-complete")" = "$stamp" ]; then
    echo "install-deps: Ceres ${version} (without SuiteSparse) in $prefix"
    return
  fi
  if [ "$(id -u)" -ne 0 ] && [ -z "${MOBMAN_DEPS_PREFIX:-}" ]; then
    echo "install-deps: Ceres ${version} is not built yet; run this script as root" >&2
    echo "install-deps: (or set MOBMAN_DEPS_PREFIX to a directory you can write)" >&2
    exit 1
  fi
  echo "install-deps: building Ceres ${version} without SuiteSparse into $prefix (about 3 min)"
  local work
  work="$(mktemp -d)"
  # EXIT, not RETURN: the error paths below leave with exit.
  trap 'rm -rf "$work"' EXIT
  fetch_ceres_source "$work" "$source_version"
  if ! echo "$sha256  $work/$tarball" | sha256sum -c --quiet -; then
    echo "install-deps: $tarball does not match its SHA-256 $sha256" >&2
    exit 1
  fi
  tar -xf "$work/$tarball" -C "$work"
  cmake -S "$work/ceres-solver-${version}" -B "$work/build" "${options[@]}" \
    -DCMAKE_INSTALL_PREFIX="$prefix" >"$work/cmake.log" 2>&1 ||
    { tail -20 "$work/cmake.log" >&2; exit 1; }
  cmake --build "$work/build" -j"$(nproc)" >"$work/build.log" 2>&1 ||
    { tail -40 "$work/build.log" >&2; exit 1; }
  rm -rf "$prefix"
  cmake --install "$work/build" >/dev/null
  echo "$stamp" >"$prefix/.mobman-complete"
  rm -rf "$work"
  trap - EXIT
  echo "install-deps: Ceres ${version} built"
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
else
  if [ "$(id -u)" -ne 0 ]; then
    echo "install-deps: missing packages: ${missing[*]}" >&2
    echo "install-deps: run this script as root (or with sudo) to install them" >&2
    exit 1
  fi
  # apt's own output goes to a log; on a fresh Debian 12 this step fetches
  # and unpacks about 600 packages (the SUNDIALS -dev package alone pulls in
  # PETSc, hypre and MPI).
  log="$(mktemp /tmp/mobman-install-deps.XXXXXX.log)"
  echo "install-deps: installing ${#missing[@]} packages and what they need from Debian's archive" \
    "(several minutes on a fresh machine; apt's output: $log)"
  echo "install-deps: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  if ! { apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}"; } \
    >"$log" 2>&1; then
    tail -30 "$log" >&2
    echo "install-deps: apt-get failed (whole log: $log)" >&2
    exit 1
  fi
  echo "install-deps: packages installed"
fi
install_ceres
