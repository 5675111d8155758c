#!/usr/bin/env bash
# The broker goes away mid-run and comes back (docs/home-automation.md, "Delivery"):
#  - measurements acknowledged by the broker (QoS 1) before it stops are all stored;
#  - while the broker is down the bridge retries with backoff; heatmpc keeps serving REST;
#  - measurements published after the broker is back but before the bridge has reconnected
#    are queued by the broker in the bridge's persistent session and delivered after;
#  - nothing acknowledged is lost, nothing is stored twice, every slot stepped once;
#  - the bridge republishes "online" and the retained state after reconnecting;
#  - kill -9 of heatmpc leaves the last will "offline" on the availability topic;
#  - and first of all: heatmpc started before its broker connects once the broker is up.
source "$(dirname "$0")/common.bash"
source "$(dirname "$0")/mqtt_common.bash"
# 0. heatmpc starts before its broker (as at boot): it keeps trying, then connects.
pick_broker_port
start_server --mqtt-host 127.0.0.1 --mqtt-port "$BROKER_PORT" --mqtt-client-id "it-outage-$$" \
  --mqtt-reconnect-max-s 4
P=heatmpc/default
sleep 1.5
api GET /api/v1/automation | jq -e '.mqtt.connected == false and (.mqtt.last_error | test("connect"))' >/dev/null ||
  fail "no broker yet, but: $(cat "$WORK/body")"
start_broker
wait_text heatmpc/status online 100
put_forecasts "$T0" 48

count_samples() {
  api GET "$H/history?series=room_temperature_c.0.1&from=$(iso "$T0")&to=$(iso $((T0 + 86400)))" |
    jq '.series["room_temperature_c.0.1"] | length'
}
wait_samples() { # wait_samples N
  local n=""
  for _ in $(seq 1 300); do n=$(count_samples); [ "$n" = "$1" ] && return 0; sleep 0.1; done
  fail "$n samples stored, expected $1"
}

# 1. Slots 0-19 acknowledged; the broker stops right after the last acknowledgement, before
# the bridge need have run them all.
for k in $(seq 0 19); do pub "$P/measurements" "$(sample $((T0 + k * 900)) 20.5)"; done
stop_broker
stopped_at=$(date +%s.%N)
wait_samples 20
api GET /api/v1/health >/dev/null
expect_status 200 "REST while the broker is down"
for _ in $(seq 1 50); do
  api GET /api/v1/automation | jq -e '.mqtt.connected == false' >/dev/null && break
  sleep 0.1
done
api GET /api/v1/automation | jq -e '.mqtt.connected == false and .mqtt.disconnects_total >= 1' >/dev/null ||
  fail "the bridge did not notice: $(cat "$WORK/body")"
sleep 3  # a few failed reconnect attempts with backoff

# 2. The broker is back; slots 20-39 are published at once, before the bridge reconnects
# (its next attempt is up to 4 s away): the broker queues them for the persistent session.
start_broker
restarted_at=$(date +%s.%N)
for k in $(seq 20 39); do pub "$P/measurements" "$(sample $((T0 + k * 900)) 20.5)"; done
early=$(count_samples)
wait_text heatmpc/status online 200
reconnected_at=$(date +%s.%N)
# 3. And 40-47 while connected; slot 30 again (a QoS 1 duplicate, as a redelivery would be).
for k in $(seq 40 47); do pub "$P/measurements" "$(sample $((T0 + k * 900)) 20.5)"; done
pub "$P/measurements" "$(sample $((T0 + 30 * 900)) 20.5)"
wait_samples 48

hist=$(api GET "$H/history?series=room_temperature_c.0.1,setpoint_supply_temperature_c&from=$(iso "$T0")&to=$(iso $((T0 + 86400)))")
[ "$(jq '.series["room_temperature_c.0.1"] | map(.[0]) | unique | length' <<<"$hist")" = 48 ] || fail "duplicate sample times"
[ "$(jq '.series["setpoint_supply_temperature_c"] | length' <<<"$hist")" = 48 ] || fail "every slot stepped once: $(jq '.series["setpoint_supply_temperature_c"] | length' <<<"$hist")"
sqlite3_count=$(api GET "$H/kpis?from=$(iso "$T0")&to=$(iso $((T0 + 48 * 900)))" | jq .control_steps)
[ "$sqlite3_count" = 48 ] || fail "$sqlite3_count control steps, expected 48"
wait_retained "$P/setpoints" ".time == \"$(iso $((T0 + 47 * 900)))\"" >/dev/null
api GET /api/v1/automation | jq -e '.mqtt.connected and .mqtt.connects_total == 2 and .mqtt.disconnects_total == 1' >/dev/null ||
  fail "reconnect: $(cat "$WORK/body")"

# 4. kill -9: the broker publishes the last will.
{ kill -9 "$SERVER_PID"; wait "$SERVER_PID"; } 2>/dev/null || true
wait "$SERVER_PID" 2>/dev/null || true
SERVER_PID=""
wait_text heatmpc/status offline 50
down_s=$(awk -v a="$stopped_at" -v b="$restarted_at" 'BEGIN { printf "%.1f", b - a }')
reconnect_s=$(awk -v a="$restarted_at" -v b="$reconnected_at" 'BEGIN { printf "%.1f", b - a }')
echo "mqtt_broker_outage: ok (broker down ${down_s} s; bridge back ${reconnect_s} s after the broker; $early of 40 samples stored before it reconnected, all 48 after, none twice; last will on kill -9)"
