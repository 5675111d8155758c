#!/usr/bin/env bash
# Node-RED from npm (package-lock.json) runs examples/node-red/flow.json against a running
# heatmpc: measurements posted through the flow run control steps, the flow's poll brings
# the new setpoints back after each, references set through the flow change the house,
# heatmpc's errors come back through the flow unchanged, and the flow polls every minute.
# Beside it, examples/node-red/actuation-flow.json (deployed in the same Node-RED, against
# Debian's mosquitto and heatmpc's MQTT bridge) routes heatmpc's actuation topics to the
# devices' topics: the valve relays and the supply setpoint follow each step, hand-published
# SG-Ready and thermostat commands reach their devices, another house's do not.
source "$(dirname "$0")/common.bash"
source "$(dirname "$0")/mqtt_common.bash"
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
NODE_RED="$ROOT/node_modules/.bin/node-red"
[ -x "$NODE_RED" ] || fail "Node-RED missing: run scripts/install-deps.sh (npm ci)"
FLOW="$ROOT/examples/node-red/flow.json"
jq -e '[.[] | select(.type == "inject" and .repeat == "60")] | length == 1' "$FLOW" >/dev/null ||
  fail "the flow does not poll every minute"

ACTUATION_FLOW="$ROOT/examples/node-red/actuation-flow.json"
start_broker
start_server --mqtt-host 127.0.0.1 --mqtt-port "$BROKER_PORT"
put_forecasts "$T0" 48
# What Node-RED sends to the devices (started first: the device topics are not retained).
mosquitto_sub -h "$MQTT_HOST" -p "$BROKER_PORT" -v -t 'shellies/#' -t 'zigbee2mqtt/#' \
  -t 'heatpump/#' -t 'panasonic_heat_pump/#' > "$WORK/devices.log" 2>&1 &
LISTENER_PIDS+=($!)

RED_DIR="$WORK/node-red"
mkdir -p "$RED_DIR"
jq -s 'add' "$FLOW" "$ACTUATION_FLOW" > "$RED_DIR/flows.json"
RED_PORT=$(node -e "const s=require('net').createServer().listen(0,'127.0.0.1',()=>{console.log(s.address().port);s.close()})")
cat > "$RED_DIR/settings.js" <<EOF
module.exports = { uiHost: "127.0.0.1", uiPort: $RED_PORT, flowFile: "flows.json",
                   credentialSecret: false, logging: { console: { level: "info" } },
                   telemetry: { enabled: false } };
EOF
MQTT_HOST=$MQTT_HOST MQTT_PORT=$BROKER_PORT \
HEATMPC_URL=$BASE HEATMPC_HOUSE=default HEATMPC_TOKEN=$HEATMPC_TOKEN \
  "$NODE_RED" --userDir "$RED_DIR" --settings "$RED_DIR/settings.js" > "$WORK/node-red.log" 2>&1 &
RED_PID=$!
red_cleanup() { kill "$RED_PID" 2>/dev/null || true; wait "$RED_PID" 2>/dev/null || true; broker_cleanup; }
trap red_cleanup EXIT
for _ in $(seq 1 300); do
  grep -q 'Started flows' "$WORK/node-red.log" && break
  kill -0 "$RED_PID" 2>/dev/null || fail "Node-RED exited: $(tail -20 "$WORK/node-red.log")"
  sleep 0.1
done
grep -q 'Started flows' "$WORK/node-red.log" || fail "Node-RED did not start: $(tail -20 "$WORK/node-red.log")"
RED=http://127.0.0.1:$RED_PORT

red() { # red METHOD PATH [BODY]: through Node-RED; the status lands in $WORK/status
  local args=(-s -o "$WORK/body" -w '%{http_code}' -X "$1")
  if [ -n "${3-}" ]; then args+=(-H 'Content-Type: application/json' --data-binary "$3"); fi
  curl "${args[@]}" "$RED$2" > "$WORK/status"
  cat "$WORK/body"
}
wait_red_setpoints() { # wait_red_setpoints TIME
  for _ in $(seq 1 100); do
    [ "$(red GET /heatmpc/setpoints | jq -r '.time // empty' 2>/dev/null)" = "$1" ] && return 0
    sleep 0.1
  done
  fail "Node-RED's setpoints are not those of $1: $(cat "$WORK/body")"
}

# The poll at start-up has brought heatmpc's initial setpoints.
for _ in $(seq 1 100); do red GET /heatmpc/setpoints | jq -e '.source == "initial"' >/dev/null 2>&1 && break; sleep 0.1; done
red GET /heatmpc/setpoints | jq -e '.source == "initial"' >/dev/null || fail "first poll: $(cat "$WORK/body")"

# Four slots of measurements through the flow: each runs a step, the poll follows it.
for k in 0 1 2 3; do
  t=$((T0 + k * 900))
  out=$(red POST /heatmpc/measurement "$(sample "$t" 20.5)")
  expect_status 200 "measurement $k through Node-RED"
  [ "$(jq -c . <<<"$out")" = '{"accepted":1,"control_steps_run":1}' ] || fail "heatmpc's answer: $out"
  wait_red_setpoints "$(iso "$t")"
done
[ "$(red GET /heatmpc/setpoints | jq -c .)" = "$(api GET "$H/setpoints" | jq -c .)" ] ||
  fail "Node-RED's setpoints differ from heatmpc's"

# References through the flow.
out=$(red PUT /heatmpc/references '{"rooms":{"0.1":22.5,"1.4":19}}')
expect_status 200 "references through Node-RED"
jq -e '.rooms["0.1"] == 22.5 and .rooms["1.4"] == 19 and .rooms["0.2"] == 21' <<<"$out" >/dev/null || fail "references: $out"
api GET "$H/references" | jq -e '.rooms["0.1"] == 22.5' >/dev/null || fail "heatmpc did not take the reference"
red POST /heatmpc/measurement "$(sample $((T0 + 4 * 900)) 20.5)" >/dev/null
wait_red_setpoints "$(iso $((T0 + 4 * 900)))"
api GET "$H/history?series=reference_c.0.1&from=$(iso "$T0")" |
  jq -e '.series["reference_c.0.1"] | last | .[1] == 22.5' >/dev/null || fail "the step did not use 22.5 C"

# heatmpc's errors come back through the flow as they are.
out=$(red POST /heatmpc/measurement '{"time":"2021-01-04T01:15:00Z","room_temperatures_c":{"9.9":20}}')
expect_status 422 "unknown room through Node-RED"
jq -e '.error.code == "unknown_room" and .error.field == "/room_temperatures_c/9.9"' <<<"$out" >/dev/null || fail "error: $out"
out=$(red PUT /heatmpc/references '{"rooms":{"0.1":40}}')
expect_status 422 "out-of-range reference through Node-RED"

# The actuation flow: the devices' last commands are heatmpc's actuation block.
device() { grep "^$1 " "$WORK/devices.log" | tail -1 | cut -d' ' -f2-; }
wait_device() { # wait_device TOPIC PAYLOAD
  for _ in $(seq 1 100); do [ "$(device "$1")" = "$2" ] && return 0; sleep 0.1; done
  fail "Node-RED sent '$(device "$1")' on $1, expected '$2': $(tail -20 "$WORK/devices.log")"
}
act=$(api GET "$H/setpoints" | jq -c .actuation)
jq -e '.heat_pump.profile == "supply_setpoint" and .valves.profile == "relays"' <<<"$act" >/dev/null ||
  fail "default profile expected: $act"
for room in 0.1 0.2; do
  wait_device "shellies/heatmpc-valve-$room/relay/0/command" "$(jq -r --arg r "$room" 'if .valves.rooms[$r].on then "on" else "off" end' <<<"$act")"
done
wait_device heatpump/enable/set "$(jq -r 'if .heat_pump.on then "ON" else "OFF" end' <<<"$act")"
supply=$(jq -r '.heat_pump.supply_temperature_c' <<<"$act")
for _ in $(seq 1 100); do
  jq -e --argjson s "$supply" '. == $s' <<<"$(device heatpump/supply_temperature/set)" >/dev/null 2>&1 && break
  sleep 0.1
done
jq -e --argjson s "$supply" '. == $s' <<<"$(device heatpump/supply_temperature/set)" >/dev/null ||
  fail "supply sent: $(device heatpump/supply_temperature/set), heatmpc: $supply"
# Other profiles' routes, by hand: another house's command first (it must not arrive).
pub heatmpc/other/actuation/heat_pump/relay_1 ON
pub heatmpc/default/actuation/heat_pump/relay_2 ON
wait_device shellies/heatmpc-sg-ready/relay/1/command on
[ -z "$(device shellies/heatmpc-sg-ready/relay/0/command)" ] || fail "another house's SG-Ready command was routed"
pub heatmpc/default/actuation/rooms/0.2/target_c 23.5
wait_device zigbee2mqtt/thermostat-0.2/set '{"current_heating_setpoint":23.5}'
pub heatmpc/default/actuation/heat_pump/curve_offset_k -2.0
wait_device panasonic_heat_pump/commands/SetZ1HeatRequestTemperature -2

hist=$(api GET "$H/history?series=room_temperature_c.0.1&from=$(iso "$T0")")
[ "$(jq '.series["room_temperature_c.0.1"] | length' <<<"$hist")" = 5 ] || fail "5 samples expected: $hist"
grep -qi 'error' "$WORK/node-red.log" && grep -i 'error' "$WORK/node-red.log" | grep -vq 'credentials' &&
  fail "Node-RED logged errors: $(grep -i error "$WORK/node-red.log")"
echo "node_red_roundtrip: ok (Node-RED $(jq -r .version "$ROOT/node_modules/node-red/package.json"): 5 measurements, 5 steps and their setpoints, references and errors through examples/node-red/flow.json; actuation-flow.json routed valves, enable, supply, SG-Ready, thermostat and curve offset to the devices)"
