#!/usr/bin/env bash
# A simulated day through the API: forecasts, 96 slots of measurements (each opens a slot
# and runs its step), setpoints advance, history/KPIs/CSV/OpenAPI answer; then a reference
# change shows in the next setpoints; then a restart resumes from stored state.
source "$(dirname "$0")/common.bash"
start_server

put_forecasts "$T0" 48
previous=""
for k in $(seq 0 95); do
  t=$((T0 + k * 900))
  out=$(api POST "$H/measurements" "$(sample "$t" 20.5)")
  expect_status 200 "measurement $k"
  [ "$(jq -r .control_steps_run <<<"$out")" = 1 ] || fail "slot $k ran $(jq .control_steps_run <<<"$out") steps"
  # A second sample inside the same slot is stored but runs no step.
  out=$(api POST "$H/measurements" "$(sample $((t + 300)) 20.6)")
  [ "$(jq -r .control_steps_run <<<"$out")" = 0 ] || fail "mid-slot sample ran a step"
  sp=$(api GET "$H/setpoints")
  now=$(jq -r .time <<<"$sp")
  [ "$now" = "$(iso "$t")" ] || fail "setpoints time $now, expected $(iso "$t")"
  [ "$now" != "$previous" ] || fail "setpoints did not advance"
  previous=$now
  if [ $((k % 4)) = 3 ]; then put_forecasts $((t + 900)) 48; fi
done
# The hierarchy decided every slot: no fallback in a day of complete data.
jq -e '.source == "comfort_mpc" or .source == "flex_off"' <<<"$sp" >/dev/null || fail "source: $sp"
jq -e '.valves_open | length == 11' <<<"$sp" >/dev/null || fail "valves: $sp"

hist=$(api GET "$H/history?series=room_temperature_c.0.1,setpoint_supply_temperature_c&from=$(iso "$T0")&to=$(iso $((T0 + 86400)))")
expect_status 200 "history"
[ "$(jq '.series["room_temperature_c.0.1"] | length' <<<"$hist")" = 192 ] || fail "192 room samples expected"
[ "$(jq '.series["setpoint_supply_temperature_c"] | length' <<<"$hist")" = 96 ] || fail "96 setpoints expected"
csv=$(api GET "$H/history?series=setpoint_heat_pump_on&format=csv")
[ "$(wc -l <<<"$csv")" = 97 ] || fail "CSV rows: $(wc -l <<<"$csv")"
api GET "$H/history/series" | jq -e '.series | index("forecast.price_dkk_per_kwh")' >/dev/null || fail "series names"
kpis=$(api GET "$H/kpis?from=$(iso "$T0")&to=$(iso $((T0 + 86400)))")
# 800 W for 24 h; rooms measured at 20.5 C (20.6 C mid-slot) against 21 C.
jq -e '.energy_kwh > 18 and .energy_kwh < 20 and .comfort_rms_k > 0.4 and .comfort_rms_k < 0.5 and .fallback_steps == 0 and .control_steps == 96' <<<"$kpis" >/dev/null || fail "kpis: $kpis"
api GET "$H/state" | jq -e '.rooms["0.1"].temperature_c | type == "number"' >/dev/null || fail "state"
api GET "$H/forecasts/prices" | jq -e '.points | length > 0' >/dev/null || fail "forecast GET"
api GET "/openapi.json" | jq -e '.paths["/api/v1/houses/{house}/measurements"].post' >/dev/null || fail "openapi"
metrics=$(curl -s "$BASE/metrics")  # whole body first: grep -q would cut the pipe (pipefail)
grep -q 'heatmpc_house_last_step_age_seconds{house="default"}' <<<"$metrics" || fail "metrics"
page=$(curl -s "$BASE/")
grep -qi '<html' <<<"$page" || fail "dashboard page"

# References: rooms 0.1-0.7 down to 15 C (below their 20.5 C): the next step closes their
# valves, and the plan is recomputed at once, whatever the hour. Raising them to 28 C, far
# above their 20.5 C, makes the recomputed plan heat; the heat pump then runs with their
# valves open, unless lowering them just switched it off: then it must not restart inside
# 3 h, and the recomputed plan knows it (the first three hours off, flex_off now).
t=$((T0 + 96 * 900))
api PUT "$H/references" '{"rooms":{"0.1":15,"0.2":15,"0.3":15,"0.4":15,"0.5":15,"0.6":15,"0.7":15}}' | jq -e '.rooms["0.1"] == 15 and .rooms["1.4"] == 21' >/dev/null || fail "PUT references (partial)"
api POST "$H/measurements" "$(sample "$t" 20.5)" >/dev/null
low=$(api GET "$H/setpoints" | jq -c '[.valves_open["0.1","0.7"]]')
[ "$low" = '[false,false]' ] || fail "after lowering 0.x to 15 C: valves $low: $(cat "$WORK/body")"
api PUT "$H/references" '{"rooms":{"0.1":28,"0.2":28,"0.3":28,"0.4":28,"0.5":28,"0.6":28,"0.7":28}}' >/dev/null
api POST "$H/measurements" "$(sample $((t + 900)) 20.5)" >/dev/null
sp=$(api GET "$H/setpoints")
high=$(jq -c '[.heat_pump_on, .valves_open["0.1","0.7"]]' <<<"$sp")
if [ "$high" != '[true,true,true]' ]; then
  jq -e '.heat_pump_on == false and .source == "flex_off"' <<<"$sp" >/dev/null ||
    fail "after raising 0.x to 28 C: $high: $sp"
  api GET "$H/budget" | jq -e '[.points[0:3][].heat_pump_on] | any | not' >/dev/null ||
    fail "the plan restarts inside the minimum off-time: $(cat "$WORK/body")"
fi
api GET "$H/budget" | jq -e '[.points[].heat_pump_on] | any' >/dev/null ||
  fail "after raising 0.x to 28 C the plan does not heat: $(cat "$WORK/body")"
api GET "$H/history?series=reference_c.0.1&from=$(iso "$t")" | jq -e '.series["reference_c.0.1"] | map(.[1]) | index(15) and index(28)' >/dev/null || fail "reference history"

# The plan's computed_at is the wall clock (as the setpoints'), planned_at the house time.
budget=$(api GET "$H/budget")
jq -e '(.computed_at | startswith("2021") | not) and (.planned_at | startswith("2021"))' <<<"$budget" >/dev/null ||
  fail "budget clocks: $(jq -c '{computed_at, planned_at}' <<<"$budget")"

# Restart resumes: same last step, references kept, the next slot steps.
before=$(api GET "$H/setpoints" | jq -r .time)
stop_server
start_server
[ "$(api GET "$H/setpoints" | jq -r .time)" = "$before" ] || fail "setpoints lost on restart"
[ "$(api GET "$H/budget" | jq -c '{computed_at, planned_at}')" = "$(jq -c '{computed_at, planned_at}' <<<"$budget")" ] ||
  fail "the plan's times changed on restart: $(cat "$WORK/body")"
[ "$(api GET "$H/references" | jq '.rooms["0.1"]')" = 28 ] || fail "references lost on restart"
out=$(api POST "$H/measurements" "$(sample $((t + 1800)) 20.5)")
[ "$(jq .control_steps_run <<<"$out")" = 1 ] || fail "no step after restart"
echo "service_day: ok (valves 0.1, 0.7 after lowering $low, heat pump and valves after raising $high)"
