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
# A missing token is refused before anything is driven.
if HEATMPC_TOKEN= "$HEATMPC" simulate --via-http "$BASE" --days 1 >/dev/null 2>"$WORK/err"; then
  fail "simulate --via-http ran without a token"
fi
grep -q "token" "$WORK/err" || fail "no token message: $(cat "$WORK/err")"
echo "service_via_http: ok ($(jq -c . <<<"$kpis"))"
