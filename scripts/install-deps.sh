#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Installs the Debian packages ehs needs to build, test and plot. Idempotent: does nothing
# (and needs no network) when everything is already installed.
set -euo pipefail
pkgs=(g++ cmake make pkg-config libeigen3-dev libboost-dev libtomlplusplus-dev libcli11-dev libfmt-dev
      libsundials-dev libceres-dev nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev python3-matplotlib python3-numpy time
      pybind11-dev python3-dev python3-pandas python3-pytest python3-distributed jupyter-nbconvert
      python3-ipykernel python3-yaml poppler-utils doxygen)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#pkgs[@]} packages present"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
