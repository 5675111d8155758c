#!/usr/bin/env bash
# Runs one libFuzzer target for HEATMPC_FUZZ_SECONDS (default 20) from its seed corpus:
#   run_fuzzer.sh FUZZER SEED_CORPUS WORK_DIR
# New inputs go to WORK_DIR/corpus (the seeds in the repository stay as they are), a crash
# to WORK_DIR/crash-*; libFuzzer's exit code is the test's. Extra libFuzzer flags come
# from HEATMPC_FUZZ_FLAGS. See docs/fuzzing.md.
set -euo pipefail
fuzzer=$1 seeds=$2 work=$3
seconds=${HEATMPC_FUZZ_SECONDS:-20}
dict=$(dirname "$0")/json.dict
mkdir -p "$work/corpus"
# Readable stacks in a finding (llvm-15, scripts/install-deps.sh).
if [ -z "${ASAN_SYMBOLIZER_PATH:-}" ] && command -v llvm-symbolizer-15 >/dev/null; then
  export ASAN_SYMBOLIZER_PATH
  ASAN_SYMBOLIZER_PATH=$(command -v llvm-symbolizer-15)
fi
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
# -seed: HEATMPC_FUZZ_SEED, 1 unless set (0: a random seed), so the short run explores the
# same way each time and a finding there is not luck of the draw; long runs set 0.
# -timeout: one input taking longer than 10 s is a finding (a hang), -rss_limit_mb: so is
# memory beyond 2 GiB; -error_exitcode makes every finding fail the run.
# shellcheck disable=SC2086
exec "$fuzzer" -max_total_time="$seconds" -seed="${HEATMPC_FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 -error_exitcode=77 \
  -timeout_exitcode=77 -print_final_stats=1 -dict="$dict" -artifact_prefix="$work/" \
  ${HEATMPC_FUZZ_FLAGS:-} "$work/corpus" "$seeds"
