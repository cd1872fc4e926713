#!/usr/bin/env bash
# Installs mobman's build and run dependencies from Debian's archive.
# Idempotent: only packages that are not installed yet are fetched.
# Usage: sudo scripts/install-deps.sh   (or as root)
set -euo pipefail

packages=(
  build-essential cmake pkg-config clang-format
  libsimbody-dev
  libsundials-dev
  libeigen3-dev
  liburdfdom-dev
  libyaml-cpp-dev
  libcli11-dev
  libtinyxml-dev
  nlohmann-json3-dev
  libgtest-dev googletest
  libbenchmark-dev
  python3 python3-matplotlib python3-numpy
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages: ${missing[*]}" >&2
  echo "install-deps: run this script as root (or with sudo) to install them" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
