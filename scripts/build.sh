#!/usr/bin/env bash
# Configures and builds heatmpc into build/ (Release with assertions off, tests on).
# Extra CMake arguments are passed through, e.g. -DHEATMPC_SANITIZE=ON. HEATMPC_BUILD_DIR
# names the build folder; HEATMPC_BUILD_TARGETS (space-separated) builds only those targets.
# With ccache installed (scripts/install-deps.sh installs it) every compile goes through it,
# keyed on paths relative to this checkout, so a second clone, a rebuild after a branch
# switch or CI on a machine that has built before compiles only what changed.
# HEATMPC_CCACHE=0 turns it off.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${HEATMPC_BUILD_DIR:-build}
launcher=()
if [ "${HEATMPC_CCACHE:-1}" != 0 ] && command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=${HEATMPC_BUILD_TYPE:-Release} "${launcher[@]}" "$@" >/dev/null
targets=()
for t in ${HEATMPC_BUILD_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$build_dir" -j "$(nproc)" "${targets[@]}"
