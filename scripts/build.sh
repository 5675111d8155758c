#!/usr/bin/env bash
# Configures and builds heatmpc into build/ (Release with assertions off, tests on).
# Extra CMake arguments are passed through, e.g. -DHEATMPC_SANITIZE=ON. HEATMPC_BUILD_DIR
# names the build folder; HEATMPC_BUILD_TARGETS (space-separated) builds only those targets.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${HEATMPC_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=${HEATMPC_BUILD_TYPE:-Release} "$@" >/dev/null
targets=()
for t in ${HEATMPC_BUILD_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$build_dir" -j "$(nproc)" "${targets[@]}"
