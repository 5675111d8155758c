#!/usr/bin/env bash
# The command line says what is wrong, names the option, and exits 2 (CLI11): unknown
# options, values out of range, missing files, conflicting options; -h and --help work on
# every level and exit 0.
set -euo pipefail
HEATMPC=${1:?usage: $0 path/to/heatmpc}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/heatmpc-cli.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# expect_usage "MESSAGE" ARGS...: exit status 2 and MESSAGE on stderr.
expect_usage() {
  local message=$1; shift
  local rc=0
  "$HEATMPC" "$@" >"$WORK/out" 2>"$WORK/err" || rc=$?
  [ "$rc" = 2 ] || fail "heatmpc $*: exit $rc, expected 2 ($(cat "$WORK/err"))"
  grep -qF -- "$message" "$WORK/err" || fail "heatmpc $*: expected '$message' in: $(cat "$WORK/err")"
}
expect_usage "heatmpc serve: The following argument was not expected: --bogus" serve --bogus
expect_usage "heatmpc simulate: --days: Value 0 not in range 1 to 60" simulate --days 0
expect_usage "heatmpc simulate: --house: cannot read house file $WORK/none.json" \
  simulate --house "$WORK/none.json"
expect_usage "heatmpc serve: --house: cannot read house file $WORK/none.json" \
  serve --house "$WORK/none.json"
expect_usage "heatmpc simulate: --controller excludes --compare" simulate --compare --controller mpc
expect_usage "heatmpc simulate: --scenario: " simulate --scenario nowhere
expect_usage "heatmpc simulate: --house-id requires --via-http" simulate --house-id x
expect_usage "heatmpc bench: A subcommand is required" bench
expect_usage "heatmpc bench flex: --instances: Value 0 not in range 1 to 100000" bench flex --instances 0
expect_usage "heatmpc serve: --log-format: " serve --log-format xml
expect_usage "heatmpc serve: --listen: 'abc' is not a port (0-65535)" serve --listen 127.0.0.1:abc \
  --data-dir "$WORK/d"
expect_usage "heatmpc simulate: --via-http drives the plain setpoints only, and the house's /actuation is heat pump 'enable_relay', valves 'relays'" \
  simulate --via-http http://127.0.0.1:9 --token t --heat-pump-profile enable_relay
expect_usage "A subcommand is required" 

for args in "-h" "--help" "serve -h" "simulate --help" "bench -h" "bench flex -h"; do
  # shellcheck disable=SC2086
  "$HEATMPC" $args >"$WORK/out" 2>&1 || fail "heatmpc $args exited $?"
  grep -q "Usage: heatmpc" "$WORK/out" || fail "heatmpc $args printed no usage: $(head -3 "$WORK/out")"
done
"$HEATMPC" --version | grep -q "^heatmpc [0-9]" || fail "--version"
echo "cli_messages: ok"
