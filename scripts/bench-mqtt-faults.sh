#!/usr/bin/env bash
# Seven days through MQTT per actuation profile, healthy and with faults
# (docs/installation-profiles.md, "Seven days through MQTT"): `heatmpc bench mqtt` with
# heatmpc serve on one side of a mosquitto broker and the device simulator on the other.
#
#   bash scripts/bench-mqtt-faults.sh [path/to/heatmpc] [DAYS] [> table.md]
#
# For each profile (4 heat-pump profiles with relays, and the supply setpoint with room
# thermostats): a healthy run (every not_following report is a false alarm), a run whose
# room 0.4 valve sticks closed after 24 h, and for SG-Ready one whose pump ignores its
# relays from the start. Prints a Markdown table: cost, cold and warm K h, the alarms with
# their kind (fault / consequence / false) and the time told otherwise when reported; the
# JSON of every run goes to $OUT (default a temporary folder, printed at the end).
# Needs mosquitto and jq; starts its own broker on a free port.
set -euo pipefail
HEATMPC=${1:-build/bin/heatmpc}
DAYS=${2:-7}
OUT=${OUT:-$(mktemp -d "${TMPDIR:-/tmp}/heatmpc-mqtt-faults.XXXXXX")}
mkdir -p "$OUT"
PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
printf 'listener %s 127.0.0.1\nallow_anonymous true\n' "$PORT" > "$OUT/mosquitto.conf"
mosquitto -c "$OUT/mosquitto.conf" > "$OUT/mosquitto.log" 2>&1 &
BROKER=$!
trap 'kill "$BROKER" 2>/dev/null || true' EXIT
for _ in $(seq 50); do
  mosquitto_pub -p "$PORT" -t heatmpc-probe -m x 2>/dev/null && break
  sleep 0.1
done

echo "| heat pump + valves | fault | cost DKK | cold K h (room 0.4) | warm K h | alarms (kind, told otherwise when reported) |"
echo "|---|---|---|---|---|---|"
run() { # run NAME PUMP VALVES FAULT-ARGS...
  local name=$1 pump=$2 valves=$3
  shift 3
  "$HEATMPC" bench mqtt --mqtt-port "$PORT" --heat-pump-profile "$pump" --valve-profile "$valves" \
    --days "$DAYS" "$@" > "$OUT/$name.json" 2> "$OUT/$name.err" ||
    { echo "bench mqtt $name failed: $(tail -5 "$OUT/$name.err")" >&2; exit 1; }
  jq -r --arg fault "${*:-none}" '
    def r2: . * 100 | round / 100;
    "| `\(.heat_pump_profile)` + \(.valve_profile) | \($fault) | \(.cost_dkk | r2) | \(.discomfort_cold_kh | r2) (\(.rooms["0.4"].cold_kh | r2)) | \(.discomfort_warm_kh | r2) | " +
    ([.following.reported | to_entries[] | "\(.key): \(.value.kind), \(.value.detected_after_s / 60 | round) min"] | if length == 0 then "none" else join("; ") end) +
    (if (.following.missed | length) > 0 then "; MISSED \(.following.missed | join(", "))" else "" end) + " |"' \
    "$OUT/$name.json"
}
for pump in supply_setpoint heating_curve_offset sg_ready enable_relay; do
  run "$pump-healthy" "$pump" relays
  run "$pump-stuck" "$pump" relays --stuck-valve 0.4 --fault-after-h 24
done
run sg_ready-ignores sg_ready relays --ignores-sg-ready
run thermostats-healthy supply_setpoint room_thermostats
run thermostats-stuck supply_setpoint room_thermostats --stuck-valve 0.4 --fault-after-h 24
echo
echo "runs in $OUT" >&2
