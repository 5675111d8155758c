#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, runs every test with ctest,
# then the two checks of outside input (docs/fuzzing.md):
#  1. the unit tests built with clang-15, ASan and UBSan (build-fuzz/, beside the fuzz
#     targets), slow, integration and multi-day closed-loop tests excluded;
#  2. the fuzz targets (tests/fuzz/, same build), each run for HEATMPC_FUZZ_SECONDS
#     (default 20) from its seed corpus.
# Any failure, crash or sanitizer report fails the script.
# HEATMPC_TEST_LABEL_EXCLUDE (default "slow") names ctest labels to skip in the main run;
# set it empty to run the slow reference comparisons too. HEATMPC_TEST_SANITIZE=0 and
# HEATMPC_TEST_FUZZ=0 skip stages 1 and 2.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each stage's wall time, printed when it ends and again as a table at the end.
stage_times=()
stage_start=$SECONDS
stage_done() {
  local took=$((SECONDS - stage_start))
  stage_times+=("$(printf '%-28s %5d s' "$1" "$took")")
  echo "test.sh: stage '$1' took ${took} s"
  stage_start=$SECONDS
}
print_stage_times() {
  echo "test.sh: stage times"
  for line in "${stage_times[@]}"; do echo "  $line"; done
  echo "  $(printf '%-28s %5d s' total "$SECONDS")"
}
trap print_stage_times EXIT
bash scripts/install-deps.sh
stage_done install
bash scripts/build.sh
stage_done build
build_dir=${HEATMPC_BUILD_DIR:-build}
exclude=${HEATMPC_TEST_LABEL_EXCLUDE-slow}
args=(--test-dir "$build_dir" --output-on-failure -j "$(nproc)")
if [ -n "$exclude" ]; then args+=(-LE "$exclude"); fi
ctest "${args[@]}"
stage_done "ctest (unit, integration, browser)"

# Stages 1 and 2 share one clang-15 build with ASan and UBSan (scripts/fuzz.sh, -O1, in
# build-fuzz/): the libraries are compiled once for the unit tests and the fuzz targets.
sanitize=${HEATMPC_TEST_SANITIZE:-1}
fuzz=${HEATMPC_TEST_FUZZ:-1}
fuzz_dir=${HEATMPC_FUZZ_BUILD_DIR:-build-fuzz}
if [ "$sanitize" != 0 ] || [ "$fuzz" != 0 ]; then
  targets=""
  [ "$sanitize" != 0 ] && targets+=" heatmpc_tests"
  [ "$fuzz" != 0 ] && targets+=" heatmpc_fuzzers"
  echo "test.sh: clang-15 build with AddressSanitizer and UndefinedBehaviorSanitizer:$targets"
  HEATMPC_FUZZ_TARGETS=$targets HEATMPC_FUZZ_RUN=0 bash scripts/fuzz.sh
  stage_done "sanitizer and fuzz build"
fi

if [ "$sanitize" != 0 ]; then
  echo "test.sh: unit tests under AddressSanitizer and UndefinedBehaviorSanitizer"
  # Unit tests only: the integration, browser and Node-RED tests run the release binary
  # above (the sanitized build makes no executable), the layering checks build nothing,
  # the fuzz targets run in the next stage, and heatmpc_slow_tests is not built here (ctest
  # lists it as *_NOT_BUILT).
  # Left out, as they ran in the main run above: the Ipopt reference enumerations
  # (thousands of third-party QP solves) and the closed loops of several simulated days
  # (the same control step thousands of times; the short loop tests run each path under the
  # sanitizers). Under ASan at -O1 those seven took 17-150 s each, 72 % of this stage's test
  # time (docs/fuzzing.md, "CI time").
  UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir "$fuzz_dir" --output-on-failure \
    -j "$(nproc)" -LE "slow|integration|fuzz" \
    -E "^layering\\.|_NOT_BUILT$|Reference\\..*(IpoptEnumeration|EqualsEnumeration)|^(CompressorCare|ClosedLoopGridLimits|ActuationComparison)\\."
  stage_done "sanitizer tests"
fi

if [ "$fuzz" != 0 ]; then
  echo "test.sh: fuzz targets, ${HEATMPC_FUZZ_SECONDS:-20} s each"
  HEATMPC_FUZZ_TARGETS=heatmpc_fuzzers bash scripts/fuzz.sh  # built above: runs them
  stage_done fuzz
fi
