#!/usr/bin/env bash
# kill -9 in the middle of a stream of measurements (most of a request's time is its
# control step): after a restart every sample that was answered 200 is in history, every
# slot such a sample fell in has its stored step (a sample that opens a slot commits with
# its step), and the loop resumes from its stored state.
source "$(dirname "$0")/common.bash"
start_server
put_forecasts "$T0" 72
acked="$WORK/acked"; : > "$acked"
(
  for k in $(seq 0 2000); do
    t=$((T0 + k * 60))
    c=$(curl -s -o /dev/null -w '%{http_code}' -X POST -H "Authorization: Bearer $HEATMPC_TOKEN" \
        -H 'Content-Type: application/json' --data-binary "$(sample "$t" 20.$((k % 10)))" "$BASE$H/measurements") || true
    if [ "$c" = 200 ]; then echo "$(iso "$t")" >> "$acked"; fi
    if [ "$c" = 000 ]; then break; fi  # the server is gone
  done
) &
streamer=$!
sleep 3
kill -9 "$SERVER_PID"
wait "$SERVER_PID" 2>/dev/null || true
wait "$streamer" || true
n=$(wc -l < "$acked")
[ "$n" -gt 10 ] || fail "only $n samples acknowledged before the kill"
start_server
api GET "$H/history?series=room_temperature_c.0.1" | jq -r '.series["room_temperature_c.0.1"][][0]' | sort > "$WORK/stored"
missing=$(sort "$acked" | comm -23 - "$WORK/stored" | wc -l)
[ "$missing" = 0 ] || fail "$missing of $n acknowledged samples lost"
api GET "$H/history?series=setpoint_supply_temperature_c" | jq -r '.series["setpoint_supply_temperature_c"][][0]' | sort > "$WORK/steps"
while read -r t; do s=$(date -u -d "$t" +%s); iso $((s - s % 900)); done < "$acked" | sort -u > "$WORK/slots"
no_step=$(comm -23 "$WORK/slots" "$WORK/steps" | wc -l)
[ "$no_step" = 0 ] || fail "$no_step slots of acknowledged samples have no stored step"
last=$(tail -1 "$WORK/stored")
sp=$(api GET "$H/setpoints" | jq -r .time)
[ "$sp" != "null" ] && [ "$(jq -r .source <<<"$(api GET "$H/setpoints")")" != initial ] || fail "no stored setpoints after restart"
last_s=$(date -u -d "$last" +%s)
out=$(api POST "$H/measurements" "$(sample $((last_s + 900)) 20.0)")
[ "$(jq .control_steps_run <<<"$out")" = 1 ] || fail "no step after restart: $out"
echo "service_crash: ok ($n acknowledged, all stored; last $last, setpoints $sp)"
