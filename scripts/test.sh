#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# README command 2: install what is needed, build into build/, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DEHS_BUILD_PYTHON=ON  # ON: also in a build/ configured before it defaulted on
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
