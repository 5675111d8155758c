#!/usr/bin/env bash
# The house controlled end to end through MQTT (docs/home-automation.md, "End to end through
# MQTT"), against Debian's mosquitto: `heatmpc bench mqtt` starts heatmpc serve and plays the
# house's hardware on the other side of the broker (sensor states as strings in, the
# actuation topics of the profile out, driving the plant twin). For three profiles over 6
# simulated hours: every slot's commands came from the actuation topics, the MPC made them,
# the plant ran the heat pump because it was told to, every room stayed in its band and
# nothing was reported not following. Two days with a stuck valve and a pump that ignores
# SG-Ready: both reported, in time, on the setpoints topic. One
# day of SG-Ready through MQTT costs and heats what `simulate` in one process does.
source "$(dirname "$0")/common.bash"
source "$(dirname "$0")/mqtt_common.bash"
start_broker

bench() { # bench ARGS... -> the JSON in $WORK/bench.json
  "$HEATMPC" bench mqtt --mqtt-port "$BROKER_PORT" "$@" > "$WORK/bench.json" 2> "$WORK/bench.err" ||
    fail "bench mqtt $*: $(cat "$WORK/bench.err" "$WORK/bench.json")"
}

for profile in "sg_ready relays" "enable_relay relays" "heating_curve_offset room_thermostats"; do
  read -r pump valves <<<"$profile"
  bench --hours 6 --heat-pump-profile "$pump" --valve-profile "$valves"
  out=$(cat "$WORK/bench.json")
  jq -e --arg p "$pump" --arg v "$valves" \
    '.error == null and .heat_pump_profile == $p and .valve_profile == $v' <<<"$out" >/dev/null ||
    fail "$profile: $out"
  # 24 slots, each answered with the profile's actuation topics and applied from them.
  jq -e '.applied.slots == 24 and .mqtt.actuation_messages > 0' <<<"$out" >/dev/null ||
    fail "$profile: not every slot applied: $(jq -c '{applied, mqtt}' <<<"$out")"
  # The comfort MPC decided every slot, and the plant's compressor ran because the topics
  # told the hardware to run it.
  jq -e '.sources.comfort_mpc == 24 and .fallback_steps == 0' <<<"$out" >/dev/null ||
    fail "$profile: sources $(jq -c '{sources, fallback_steps}' <<<"$out")"
  jq -e '.applied.heat_pump_on_slots > 0 and .applied.valve_open_room_slots > 0 and .energy_kwh > 1' \
    <<<"$out" >/dev/null || fail "$profile: the hardware never heated: $(jq -c '{applied, energy_kwh}' <<<"$out")"
  # Every room in its band (0.5 K cold, 1.5 K warm): under 0.25 K h outside it in 6 h.
  jq -e '[.rooms[] | .cold_kh + .warm_kh] | max < 0.25' <<<"$out" >/dev/null ||
    fail "$profile: a room left its band: $(jq -c '.rooms' <<<"$out")"
  # A house that does what it is told is never reported not following.
  jq -e '.following.not_following_slots == 0' <<<"$out" >/dev/null ||
    fail "$profile: a false not_following: $(jq -c '.following' <<<"$out")"
  echo "mqtt_device_loop: $pump + $valves, 6 h: $(jq -r '"cost \(.cost_dkk * 100 | round / 100) DKK, \(.energy_kwh * 100 | round / 100) kWh, worst room \([.rooms[] | .cold_kh + .warm_kh] | max * 1000 | round / 1000) K h, \(.mqtt.wall_s * 10 | round / 10) s"' <<<"$out")"
done

# Faults behind the broker: from hour 6 room 0.4's valve stays closed whatever its relay
# says, and the pump ignores its SG-Ready relays from the start. Both reach heatmpc only
# through the measurements the device posts; both must come back on the setpoints topic
# (what Home Assistant's not_following sensor reads) once the house has been told otherwise
# for not_following_after_s (plus the quarter that samples it; a valve's time adds up over
# its openings), and nothing else may be reported before the faults began.
bench --days 2 --heat-pump-profile sg_ready --stuck-valve 0.4 --fault-after-h 6 --ignores-sg-ready
out=$(cat "$WORK/bench.json")
jq -e '.following.missed == [] and .following.false_alarms == 0' <<<"$out" >/dev/null ||
  fail "faults not reported: $(jq -c '.following' <<<"$out")"
jq -e '.following.reported["valve:0.4"].kind == "fault" and
  ([.following.reported.heat_pump, .following.reported.supply] | map(select(. != null and .kind == "fault")) | length) >= 1' \
  <<<"$out" >/dev/null || fail "the wrong actuators reported: $(jq -c '.following.reported' <<<"$out")"
jq -e '[.following.reported[] | select(.kind == "fault") | .detected_after_s <= $after + 900] | all' \
  --argjson after "$(jq '.following.not_following_after_s' <<<"$out")" <<<"$out" >/dev/null ||
  fail "a fault reported late: $(jq -c '.following.reported' <<<"$out")"
echo "mqtt_device_loop: faults reported through MQTT: $(jq -r '[.following.reported | to_entries[] | "\(.key) after \(.value.detected_after_s / 60) min told otherwise"] | join(", ")' <<<"$out")"

# One day of SG-Ready: through MQTT as in one process (the same plant, weather, prices and
# seeds; the MQTT side rounds sensor states to 0.01 K): cost within 10 %, discomfort within
# 0.5 K h.
bench --days 1 --heat-pump-profile sg_ready
via_mqtt=$(cat "$WORK/bench.json")
"$HEATMPC" simulate --controller mpc --heat-pump-profile sg_ready --days 1 --json "$WORK/sim.json" \
  > "$WORK/sim.out" 2>&1 || fail "simulate: $(cat "$WORK/sim.out")"
jq -e --slurpfile sim "$WORK/sim.json" '
  (.cost_dkk - $sim[0].mpc.cost_dkk | fabs) <= 0.1 * $sim[0].mpc.cost_dkk and
  (.discomfort_kh - $sim[0].mpc.discomfort_kh | fabs) <= 0.5 and .applied.slots == 96' \
  <<<"$via_mqtt" >/dev/null ||
  fail "one day via MQTT $(jq -c '{cost_dkk, discomfort_kh}' <<<"$via_mqtt") vs in process $(jq -c '.mpc | {cost_dkk, discomfort_kh}' "$WORK/sim.json")"
echo "mqtt_device_loop: ok (one day of sg_ready: $(jq -r '"\(.cost_dkk * 100 | round / 100) DKK, \(.discomfort_kh * 100 | round / 100) K h"' <<<"$via_mqtt") through MQTT, $(jq -r '.mpc | "\(.cost_dkk * 100 | round / 100) DKK, \(.discomfort_kh * 100 | round / 100) K h"' "$WORK/sim.json") in one process)"
