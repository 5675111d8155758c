#!/usr/bin/env bash
# Configures and builds heatmpc into build/ (Release with assertions off, tests on).
# Extra CMake arguments are passed through, e.g. -DHEATMPC_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${HEATMPC_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=${HEATMPC_BUILD_TYPE:-Release} "$@" >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
