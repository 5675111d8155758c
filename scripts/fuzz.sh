#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/) with clang-15, ASan and UBSan into build-fuzz/
# (HEATMPC_FUZZ_BUILD_DIR) and runs each under ctest for HEATMPC_FUZZ_SECONDS (default
# 20) from its seed corpus: the short form scripts/test.sh runs. Any crash, sanitizer
# report, timeout or broken invariant fails it. Longer runs: docs/fuzzing.md.
# HEATMPC_FUZZ_TARGETS (default heatmpc_fuzzers) names what to build: scripts/test.sh adds
# heatmpc_tests, the unit tests built in the same tree with the same sanitizers, so the
# libraries are compiled once for both stages. HEATMPC_FUZZ_RUN=0 builds without running.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${HEATMPC_FUZZ_BUILD_DIR:-build-fuzz}
launcher=()
if [ "${HEATMPC_CCACHE:-1}" != 0 ] && command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1  # as scripts/build.sh
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
# -O1 -g: libFuzzer's usual trade-off (fast enough, readable stacks); assertions stay off
# as in the release build, so what is fuzzed is what ships.
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++-15 \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" \
  -DHEATMPC_FUZZ=ON -DHEATMPC_BUILD_TESTS=ON "${launcher[@]}" "$@" >/dev/null
targets=()
for t in ${HEATMPC_FUZZ_TARGETS:-heatmpc_fuzzers}; do targets+=(--target "$t"); done
cmake --build "$build_dir" -j "$(nproc)" "${targets[@]}"
if [ "${HEATMPC_FUZZ_RUN:-1}" != 0 ]; then
  ctest --test-dir "$build_dir" --output-on-failure -L fuzz -j "${HEATMPC_FUZZ_PARALLEL:-$(nproc)}"
fi
