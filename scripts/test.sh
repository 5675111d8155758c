#!/usr/bin/env bash
# The README's test command: installs what is missing, builds, runs every test with ctest,
# then the two checks of outside input (docs/fuzzing.md):
#  1. the unit tests built with ASan and UBSan (-DHEATMPC_SANITIZE=ON, build-sanitize/),
#     slow and integration tests excluded;
#  2. the fuzz targets (tests/fuzz/, clang-15, build-fuzz/), each run for
#     HEATMPC_FUZZ_SECONDS (default 20) from its seed corpus.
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

if [ "${HEATMPC_TEST_SANITIZE:-1}" != 0 ]; then
  echo "test.sh: unit tests under AddressSanitizer and UndefinedBehaviorSanitizer"
  sanitize_dir=${HEATMPC_SANITIZE_BUILD_DIR:-build-sanitize}
  HEATMPC_BUILD_DIR=$sanitize_dir HEATMPC_BUILD_TARGETS=heatmpc_tests \
    bash scripts/build.sh -DHEATMPC_SANITIZE=ON
  stage_done "sanitizer build"
  # Unit tests only: the integration, browser and Node-RED tests run the release binary
  # above (the sanitized build makes no executable), the layering check builds nothing,
  # and heatmpc_slow_tests is not built here (ctest lists it as *_NOT_BUILT).
  # The Ipopt reference enumerations (thousands of third-party QP solves, minutes under
  # ASan) check optimality, which the main run above already did; here they add no memory
  # check of our input handling, so they are left out.
  UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir "$sanitize_dir" --output-on-failure \
    -j "$(nproc)" -LE "slow|integration" \
    -E "^layering\\.|_NOT_BUILT$|Reference\\..*IpoptEnumeration"
  stage_done "sanitizer tests"
fi

if [ "${HEATMPC_TEST_FUZZ:-1}" != 0 ]; then
  echo "test.sh: fuzz targets, ${HEATMPC_FUZZ_SECONDS:-20} s each"
  bash scripts/fuzz.sh
  stage_done fuzz
fi
