#!/usr/bin/env bash
# A full database (the hidden --max-db-pages limit stands in for a full disk): a post
# answers 507 storage_full and stores nothing, setpoint reads go on, the house's status
# says why, a kill -9 and restart lose nothing acknowledged, and once space is freed
# (rewinding the clock deletes the newer rows) writes succeed again without a restart.
source "$(dirname "$0")/common.bash"
start_server --max-db-pages 120
acked="$WORK/acked"; : > "$acked"
code=""
for k in $(seq 0 400); do
  t=$((T0 + k * 900))  # every sample opens a slot: a step and its loop snapshot
  api POST "$H/measurements" "$(sample "$t" 20.$((k % 10)))" >/dev/null
  code=$(status)
  [ "$code" = 200 ] || break
  iso "$t" >> "$acked"
done
[ "$code" = 507 ] || fail "expected 507 once the database is full, got $code: $(cat "$WORK/body")"
jq -e '.error.code == "storage_full" and (.error.message | test("full"))' "$WORK/body" >/dev/null ||
  fail "507 without storage_full: $(cat "$WORK/body")"
refused=$(iso "$t")
n=$(wc -l < "$acked")
[ "$n" -ge 1 ] || fail "nothing was stored before the database was full"
api GET "$H/setpoints" >/dev/null
expect_status 200 "setpoints while full"
api GET "$H" | jq -e '.status.storage_error | test("full")' >/dev/null || fail "no storage_error in status"
history() {
  api GET "$H/history?series=room_temperature_c.0.1&from=$(iso "$T0")" |
    jq -r '.series["room_temperature_c.0.1"][][0]'
}
history > "$WORK/stored"
diff -q "$acked" "$WORK/stored" >/dev/null || fail "history is not exactly what was acknowledged"

kill -9 "$SERVER_PID"; wait "$SERVER_PID" 2>/dev/null || true; SERVER_PID=""
start_server --max-db-pages 120
history > "$WORK/stored"
diff -q "$acked" "$WORK/stored" >/dev/null || fail "history after restart is not what was acknowledged"
! grep -qx "$refused" "$WORK/stored" || fail "the refused sample was stored"

# Free space: rewinding the clock to the second slot deletes what came after it.
api POST "$H/clock/rewind" "{\"to\":\"$(iso $((T0 + 900)))\"}" >/dev/null
expect_status 200 "rewind while full"
out=$(api POST "$H/measurements" "$(sample $((T0 + 900)) 21.0)")
expect_status 200 "a post once space was freed"
[ "$(jq .control_steps_run <<<"$out")" = 1 ] || fail "no step after space returned: $out"
api GET "$H" | jq -e '.status.storage_error == null' >/dev/null || fail "storage_error not cleared"
echo "service_disk_full: ok ($n samples acknowledged, then 507 storage_full; recovered after freeing space)"
