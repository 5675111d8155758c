#!/usr/bin/env bash
# Retention thinning under kill -9: a house with ten days of hourly samples is restarted
# with a one-day window; the server is killed with -9 while it thins. After a restart the
# thinning completes, every sample answered 200 is still in history (as its quarter-hour
# mean), the raw rows of the thinned days are gone, and the house steps on.
source "$(dirname "$0")/common.bash"
DAYS=10
start_server
put_forecasts "$T0" $((DAYS * 24 + 24))
acked="$WORK/acked"; : > "$acked"
for d in $(seq 0 $((DAYS - 1))); do
  body=""
  for h in $(seq 0 23); do
    t=$((T0 + d * 86400 + h * 3600))
    body+="${body:+,}$(sample "$t" "20.$(( (d + h) % 10 ))")"
  done
  api POST "$H/measurements" "{\"samples\":[$body]}" >/dev/null
  expect_status 200 "POST day $d"
  for h in $(seq 0 23); do iso $((T0 + d * 86400 + h * 3600)) >> "$acked"; done
done
last_s=$((T0 + (DAYS - 1) * 86400 + 23 * 3600))
stop_server

# Thinning starts right after "listening"; kill as soon as the first day is thinned.
start_server --retention-days 1
for _ in $(seq 1 500); do
  grep -q "retention: house 'default': thinned" "$WORK/server.log" && break
  sleep 0.01
done
kill -9 "$SERVER_PID"
wait "$SERVER_PID" 2>/dev/null || true
SERVER_PID=""
before_kill=$(grep -c "retention: house 'default': thinned" "$WORK/server.log" || true)
[ "$before_kill" -ge 1 ] || fail "no day thinned before the kill"

start_server --retention-days 1
# Newest 2021-01-13T23:00Z, window 1 day: the days before 2021-01-12 are thinned.
cutoff=$((T0 + (DAYS - 2) * 86400))
# A day committed just before the kill may not have been logged: allow one less.
for _ in $(seq 1 400); do
  after=$(grep -c "retention: house 'default': thinned" "$WORK/server.log" || true)
  [ "$((before_kill + after))" -ge $((DAYS - 3)) ] && break
  sleep 0.05
done
sleep 1
after=$(grep -c "retention: house 'default': thinned" "$WORK/server.log" || true)
[ "$((before_kill + after))" -ge $((DAYS - 3)) ] ||
  fail "thinned $before_kill days before the kill and $after after; expected $((DAYS - 2)) in all"
n=$(api GET "$H/history?series=setpoint_supply_temperature_c&from=$(iso "$T0")&to=$(iso "$cutoff")" | jq '.series["setpoint_supply_temperature_c"] | length')
api GET "$H/history?series=room_temperature_c.0.1&from=$(iso "$T0")&to=$(iso $((last_s + 1)))" |
  jq -r '.series["room_temperature_c.0.1"][][0]' | sort > "$WORK/stored"
missing=$(sort "$acked" | comm -23 - "$WORK/stored" | wc -l)
[ "$missing" = 0 ] || fail "$missing of $(wc -l < "$acked") acknowledged samples lost"
[ "$n" = $(((DAYS - 2) * 24)) ] || fail "expected $(((DAYS - 2) * 24)) thinned step points, got $n"
kpis=$(api GET "$H/kpis?from=$(iso "$T0")&to=$(iso $((last_s + 3600)))")
[ "$(jq .control_steps <<<"$kpis")" = $((DAYS * 24)) ] || fail "KPIs lost steps: $kpis"
out=$(api POST "$H/measurements" "$(sample $((last_s + 3600)) 20.0)")
[ "$(jq .control_steps_run <<<"$out")" = 1 ] || fail "no step after restart: $out"
# scripts/install-deps.sh installs the sqlite3 shell: without it these checks would not run.
command -v sqlite3 >/dev/null || fail "the sqlite3 shell is missing (scripts/install-deps.sh installs it)"
stop_server
ok=$(sqlite3 "$WORK/data/heatmpc.sqlite" "PRAGMA integrity_check")
[ "$ok" = ok ] || fail "integrity_check: $ok"
raw=$(sqlite3 "$WORK/data/heatmpc.sqlite" "SELECT COUNT(*) FROM measurements WHERE time_s < $cutoff")
[ "$raw" = 0 ] || fail "$raw raw samples older than the window remain"
echo "service_retention: ok ($before_kill days thinned before kill -9, $after after restart; all $(wc -l < "$acked") samples in history)"
