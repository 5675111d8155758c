#!/usr/bin/env bash
# A reference storm through the real server: the plant simulator drives the default house
# for 28 simulated days while an automation changes room references at random slots
# (several changes inside one hour, across heat-pump switches, on several rooms). Once such
# a replan inside the hour after a mid-hour switch aborted the whole server. Asserts: the
# server survives every step, answers no 5xx, the minimum on- and off-times hold on the
# plant, and the storm did hit the once-fatal sequence.
source "$(dirname "$0")/common.bash"
start_server

out=$("$HEATMPC" simulate --via-http "$BASE" --days 28 --seed 5 --reference-storm 0.3) ||
  fail "simulate --via-http with a reference storm: $out"
echo "storm: $out"
jq -e '.error == null and .slots == 2688 and .control_steps == 2688' <<<"$out" >/dev/null ||
  fail "every slot must step: $out"
jq -e '.reference_changes > 500' <<<"$out" >/dev/null || fail "too few reference changes: $out"
jq -e '.changes_after_mid_hour_switch > 0' <<<"$out" >/dev/null ||
  fail "the storm never replanned after a switch inside the hour: $out"
jq -e '.shortest_on_run_s >= 3600 and .shortest_off_run_s >= 10800' <<<"$out" >/dev/null ||
  fail "minimum on/off time broken: $out"
jq -e '.plant_restart_refusals == 0' <<<"$out" >/dev/null ||
  fail "the plant refused a restart inside its minimum off-time: $out"
jq -e '.sources.comfort_mpc > 0 and .sources.flex_off > 0' <<<"$out" >/dev/null ||
  fail "expected both MPC sources: $out"
kill -0 "$SERVER_PID" || fail "the server died"
metrics=$(curl -s "$BASE/metrics")
if grep -E 'heatmpc_http_requests_total\{[^}]*status="5[0-9][0-9]"' <<<"$metrics"; then
  fail "the server answered 5xx during the storm"
fi
if grep -q '^heatmpc_control_step_exceptions_total' <<<"$metrics"; then
  fail "a control step raised: $(grep heatmpc_control_step_exceptions_total <<<"$metrics")"
fi
api GET "$H/kpis" | jq -e '.fallback_steps == 0' >/dev/null || fail "fallback steps: $(cat "$WORK/body")"
stop_server
echo "service_reference_storm: ok"
