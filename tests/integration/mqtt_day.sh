#!/usr/bin/env bash
# A full day through MQTT only (docs/home-automation.md), against Debian's mosquitto:
# forecasts and 96 slots of measurements published on command topics, references changed
# by the REST body and by a bare number as Home Assistant's climate entity sends it,
# setpoints read back from the retained topics after every slot; bad input answered on the
# error topic with REST's error body and nothing stored; Home Assistant discovery checked
# against its documented schema; REST and MQTT agree at the end; a 5 s keep-alive survives
# every control step; SIGTERM leaves "offline" retained.
source "$(dirname "$0")/common.bash"
source "$(dirname "$0")/mqtt_common.bash"
HERE=$(dirname "$0")
start_broker
start_server --mqtt-host 127.0.0.1 --mqtt-port "$BROKER_PORT" --mqtt-client-id "it-day-$$" \
  --mqtt-keepalive-s 5
P=heatmpc/default
wait_text heatmpc/status online
start_listener "$P/result" "$WORK/results.txt"
start_listener "$P/error" "$WORK/errors.txt"

# Discovery: every retained config, with the state topics the templates read.
sleep 1
mosquitto_sub -h 127.0.0.1 -p "$BROKER_PORT" -v --retained-only -t 'homeassistant/#' \
  -t 'heatmpc/#' -W 2 > "$WORK/retained.txt" 2>/dev/null || true
node "$HERE/ha_discovery_check.mjs" "$WORK/retained.txt" homeassistant default 11 ||
  fail "discovery messages of a fresh house"

results() { grep -c . "$WORK/results.txt" || true; }
wait_results() { # wait_results N
  for _ in $(seq 1 200); do [ "$(results)" -ge "$1" ] && return 0; sleep 0.05; done
  fail "only $(results) results, expected $1: $(tail -3 "$WORK/errors.txt")"
}

# Forecasts through MQTT too (the REST PUT bodies).
forecast_bodies() { # FROM_S HOURS -> weather and prices bodies in $W_BODY, $P_BODY
  local from=$1 hours=$2 w="" p=""
  for h in $(seq 0 $((hours - 1))); do
    local t; t=$(iso $((from + h * 3600)))
    w+="${w:+,}{\"time\":\"$t\",\"outdoor_temperature_c\":1.0,\"solar_irradiance_w_m2\":0}"
    p+="${p:+,}{\"time\":\"$t\",\"price_dkk_per_kwh\":0.$(( (h % 9) + 1 ))}"
  done
  W_BODY="{\"issued_at\":\"$(iso "$from")\",\"points\":[$w]}"
  P_BODY="{\"points\":[$p]}"
}
forecast_bodies "$T0" 48
pub "$P/forecasts/weather/set" "$W_BODY"
pub "$P/forecasts/prices/set" "$P_BODY"
wait_results 2

# Bad input: REST's error, on the error topic, and nothing stored.
pub "$P/measurements" '{"time":"2021-01-04T00:00:00Z","room_temperatures_c":{"0.1":"warm"}}'
pub "$P/measurements" '{"time":"2021-01-04T00:00:00Z","room_temperatures_c":{"9.9":20}}'
pub "$P/measurements" '{not json'
pub "$P/rooms/0.1/reference/set" '40'
for _ in $(seq 1 100); do [ "$(grep -c . "$WORK/errors.txt")" -ge 4 ] && break; sleep 0.05; done
errors=$(cut -d' ' -f2- "$WORK/errors.txt")
[ "$(jq -s length <<<"$errors")" = 4 ] || fail "4 errors expected: $errors"
jq -se '.[0].http_status == 422 and .[0].error.field == "/room_temperatures_c/0.1" and .[0].error.code != null' <<<"$errors" >/dev/null || fail "type error: $errors"
jq -se '.[1].http_status == 422 and .[1].error.field == "/room_temperatures_c/9.9"' <<<"$errors" >/dev/null || fail "unknown room: $errors"
jq -se '.[2].http_status == 400 and .[2].error.code == "malformed_json"' <<<"$errors" >/dev/null || fail "malformed: $errors"
jq -se '.[3].http_status == 422 and .[3].topic == "heatmpc/default/rooms/0.1/reference/set"' <<<"$errors" >/dev/null || fail "range: $errors"
rest=$(api POST "$H/measurements" '{"time":"2021-01-04T00:00:00Z","room_temperatures_c":{"0.1":"warm"}}')
[ "$(jq -c .error <<<"$rest")" = "$(jq -sc '.[0].error' <<<"$errors")" ] || fail "REST and MQTT disagree: $rest"
[ "$(api GET "$H/history?series=room_temperature_c.0.1" | jq '.series["room_temperature_c.0.1"] | length')" = 0 ] ||
  fail "bad input was stored"

# The day: one sample per slot, plus one inside the slot; setpoints from the retained topic.
start_s=$(date +%s.%N)
sent=2
for k in $(seq 0 95); do
  t=$((T0 + k * 900))
  pub "$P/measurements" "$(sample "$t" 20.5)"
  pub "$P/measurements" "$(sample $((t + 300)) 20.6)"
  sent=$((sent + 2))
  wait_results "$sent"
  wait_retained "$P/setpoints" ".time == \"$(iso "$t")\"" >/dev/null
  if [ "$k" = 40 ]; then
    # Rooms 0.1-0.7 down to 15 C (REST's body), and 1.1 to 22.5 C as a bare number.
    pub "$P/references/set" '{"rooms":{"0.1":15,"0.2":15,"0.3":15,"0.4":15,"0.5":15,"0.6":15,"0.7":15}}'
    pub "$P/rooms/1.1/reference/set" '22.5'
    sent=$((sent + 2))
    wait_results "$sent"
    wait_retained "$P/references" '.rooms["0.1"] == 15 and .rooms["1.1"] == 22.5' >/dev/null
  fi
  if [ "$k" = 41 ]; then
    sp=$(retained "$P/setpoints")
    [ "$(jq -c '[.valves_open["0.1","0.7"]]' <<<"$sp")" = '[false,false]' ] ||
      fail "after lowering 0.x to 15 C the valves stay open: $sp"
  fi
  if [ $((k % 4)) = 3 ]; then
    forecast_bodies $((t + 900)) 48
    pub "$P/forecasts/weather/set" "$W_BODY"
    pub "$P/forecasts/prices/set" "$P_BODY"
    sent=$((sent + 2))
  fi
done
wait_results "$sent"
end_s=$(date +%s.%N)
steps=$(grep -c '"control_steps_run":1' "$WORK/results.txt")
[ "$steps" = 96 ] || fail "$steps control steps from MQTT, expected 96"

sp=$(retained "$P/setpoints")
jq -e '.source == "comfort_mpc" or .source == "flex_off"' <<<"$sp" >/dev/null || fail "source: $sp"
[ "$(jq -c . <<<"$sp")" = "$(api GET "$H/setpoints" | jq -c .)" ] || fail "retained setpoints differ from REST"
[ "$(retained "$P/budget" | jq -c .)" = "$(api GET "$H/budget" | jq -c .)" ] || fail "budget differs from REST"
[ "$(retained "$P/state" | jq -c .)" = "$(api GET "$H/state" | jq -c .)" ] || fail "state differs from REST"
step=$(retained "$P/step")
jq -e --arg t "$(iso $((T0 + 95 * 900)))" '.time == $t and (.source | type == "string") and has("reason")' <<<"$step" >/dev/null || fail "step: $step"
kpis=$(retained "$P/kpis")
rest_kpis=$(api GET "$H/kpis?from=$(iso "$T0")&to=$(iso $((T0 + 86400)))")
jq -e '.control_steps == 96 and .fallback_steps == 0 and .energy_kwh > 18' <<<"$kpis" >/dev/null || fail "kpis: $kpis"
[ "$(jq .cost_dkk <<<"$kpis")" = "$(jq .cost_dkk <<<"$rest_kpis")" ] || fail "KPIs differ: $kpis vs $rest_kpis"
hist=$(api GET "$H/history?series=room_temperature_c.0.1,reference_c.1.1&from=$(iso "$T0")&to=$(iso $((T0 + 86400)))")
[ "$(jq '.series["room_temperature_c.0.1"] | length' <<<"$hist")" = 192 ] || fail "192 samples expected"
jq -e '.series["reference_c.1.1"] | map(.[1]) | index(22.5)' <<<"$hist" >/dev/null || fail "bare-number reference not used"

# Discovery again, now that every field has a value.
mosquitto_sub -h 127.0.0.1 -p "$BROKER_PORT" -v --retained-only -t 'homeassistant/#' \
  -t 'heatmpc/#' -W 2 > "$WORK/retained.txt" 2>/dev/null || true
node "$HERE/ha_discovery_check.mjs" "$WORK/retained.txt" homeassistant default 11 ||
  fail "discovery messages after a day"
automation=$(api GET /api/v1/automation)
jq -e '.mqtt.connected and .mqtt.disconnects_total == 0 and .mqtt.commands_rejected_total == 4' <<<"$automation" >/dev/null ||
  fail "the bridge lost its 5 s keep-alive or miscounted: $automation"
curl -s "$BASE/metrics" > "$WORK/metrics"
grep -q '^heatmpc_mqtt_connected 1' "$WORK/metrics" || fail "metrics lack heatmpc_mqtt_connected"
# How long the steps held a worker while the network loop kept the 5 s keep-alive.
step_mean_ms=$(awk '/^heatmpc_control_step_duration_seconds_sum/ {s=$2} /^heatmpc_control_step_duration_seconds_count/ {n=$2} END { printf "%.0f", 1000 * s / n }' "$WORK/metrics")
step_over_100ms=$(awk '/^heatmpc_control_step_duration_seconds_bucket\{le="0.1"\}/ {a=$2} /^heatmpc_control_step_duration_seconds_count/ {n=$2} END { print n - a }' "$WORK/metrics")
api GET /api/v1/health | jq -e '.automation.mqtt.connected' >/dev/null || fail "health: $(cat "$WORK/body")"

# A burst of 200 samples inside one slot (no control step): messages per second end to end.
burst_file="$WORK/burst.txt"
for i in $(seq 1 200); do sample $((T0 + 96 * 900 + i)) 20.7; echo; done > "$burst_file"
burst_start=$(date +%s.%N)
mosquitto_pub -h 127.0.0.1 -p "$BROKER_PORT" -q 1 -t "$P/measurements" -l < "$burst_file"
sent=$((sent + 200))
wait_results "$sent"
burst_end=$(date +%s.%N)

stop_server
[ "$(retained heatmpc/status)" = offline ] || fail "no offline after SIGTERM"
day_s=$(awk -v a="$start_s" -v b="$end_s" 'BEGIN { printf "%.1f", b - a }')
burst_rate=$(awk -v a="$burst_start" -v b="$burst_end" 'BEGIN { printf "%.0f", 200 / (b - a) }')
echo "mqtt_day: ok (96 slots and 192 samples through MQTT in ${day_s} s, burst of 200 samples at ${burst_rate} messages/s, 4 bad messages answered on the error topic; control steps ${step_mean_ms} ms mean, $step_over_100ms over 100 ms, no disconnect at a 5 s keep-alive)"
