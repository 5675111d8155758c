#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, runs every test with ctest.
# HEATMPC_TEST_LABEL_EXCLUDE (default "slow") names ctest labels to skip; set it empty to
# run the slow reference comparisons too.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
build_dir=${HEATMPC_BUILD_DIR:-build}
exclude=${HEATMPC_TEST_LABEL_EXCLUDE-slow}
args=(--test-dir "$build_dir" --output-on-failure -j "$(nproc)")
if [ -n "$exclude" ]; then args+=(-LE "$exclude"); fi
ctest "${args[@]}"
