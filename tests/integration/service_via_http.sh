#!/usr/bin/env bash
# heatmpc simulate --via-http: the plant simulator drives the default house through the real
# server for a simulated day; every slot runs a control step, history and KPIs show the day,
# and the setpoints came from the MPC hierarchy, not from fallbacks.
source "$(dirname "$0")/common.bash"
start_server

out=$("$HEATMPC" simulate --via-http "$BASE" --days 1 --seed 3) || fail "simulate --via-http: $out"
jq -e '.slots == 96 and .control_steps == 96 and .error == null' <<<"$out" >/dev/null ||
  fail "expected 96 slots and steps: $out"
from=$(api GET "$H/history?series=setpoint_supply_temperature_c" | jq -r '.series["setpoint_supply_temperature_c"][0][0]')
[ "$from" != "null" ] || fail "no setpoints in history"
n=$(api GET "$H/history?series=setpoint_supply_temperature_c&from=$from" | jq '.series["setpoint_supply_temperature_c"] | length')
[ "$n" = 96 ] || fail "expected 96 stored setpoints, got $n"
kpis=$(api GET "$H/kpis?from=$from")
jq -e '.fallback_steps == 0 and .energy_kwh > 1' <<<"$kpis" >/dev/null || fail "kpis: $kpis"
api GET "$H/budget" | jq -e '.points | length == 24' >/dev/null || fail "no 24 h plan"
# A second run resumes after the house's newest data (a stepped slot cannot step again)
# instead of stepping nothing and exiting 0.
last=$(api GET "$H" | jq -r .status.last_step)
out=$("$HEATMPC" simulate --via-http "$BASE" --days 1 --seed 4) || fail "second simulate --via-http: $out"
jq -e --arg last "$last" '.control_steps == 96 and .start > $last' <<<"$out" >/dev/null ||
  fail "the second run did not resume after $last: $out"
# Driving slots the server has already stepped is an error (exit 1, JSON on stdout).
if out=$("$HEATMPC" simulate --via-http "$BASE" --days 1 --start "$from" 2>"$WORK/err"); then
  fail "a drive that stepped nothing exited 0: $out"
fi
jq -e '.error != null or .control_steps == 0' <<<"$out" >/dev/null || fail "no JSON report: $out"
grep -q "no control step\|older than" "$WORK/err" || fail "no message: $(cat "$WORK/err")"
stop_server
# A server without --replay refuses 2021 times for a house with no history: exit 1, JSON.
rm -rf "$WORK/data"
start_strict_server
if out=$("$HEATMPC" simulate --via-http "$BASE" --days 1 2>"$WORK/err"); then
  fail "a refused drive exited 0: $out"
fi
jq -e '.error | test("time_too_early")' <<<"$out" >/dev/null || fail "refusal not reported as JSON: $out"
# A missing token is refused before anything is driven.
if HEATMPC_TOKEN= "$HEATMPC" simulate --via-http "$BASE" --days 1 >/dev/null 2>"$WORK/err"; then
  fail "simulate --via-http ran without a token"
fi
grep -q "token" "$WORK/err" || fail "no token message: $(cat "$WORK/err")"
echo "service_via_http: ok ($(jq -c . <<<"$kpis"))"
