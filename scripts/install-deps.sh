#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Installs exactly what roomscan's build, tests and demo need on Debian 12. Idempotent and fast when
# everything is already there (checked with dpkg -s).
set -euo pipefail

PACKAGES=(
  build-essential cmake make pkg-config ccache clang-format clang libclang-rt-14-dev
  libpcl-dev libeigen3-dev libflann-dev libboost-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev
  libceres-dev
  libcgal-dev
  python3-dev python3-numpy pybind11-dev python3-pybind11 python3-pytest python3-dask python3-distributed
  xvfb xauth
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg -s "$p" >/dev/null 2>&1; then missing+=("$p"); fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
