#!/usr/bin/env bash
# heatmpc backup while the server runs and writes, then heatmpc restore into a fresh data
# folder: the restored server has exactly the history the backup had; a backup never
# overwrites a file, a restore never runs beside a server and never silently replaces a
# database; a file that is not a heatmpc database is refused.
source "$(dirname "$0")/common.bash"
start_server
put_forecasts "$T0" 24
for k in $(seq 0 7); do api POST "$H/measurements" "$(sample $((T0 + k * 900)) 20.5)" >/dev/null; done
expect_status 200 "measurements before the backup"
rooms_at() { # the number of stored room 0.1 samples the running server reports
  api GET "$H/history?series=room_temperature_c.0.1&from=$(iso "$T0")&to=$(iso $((T0 + 86400)))" |
    jq '.series["room_temperature_c.0.1"] | length'
}
before=$(rooms_at)
[ "$before" -eq 8 ] || fail "expected 8 stored samples before the backup, got $before"

# The backup runs while a writer posts to the server.
( for k in $(seq 8 23); do api POST "$H/measurements" "$(sample $((T0 + k * 900)) 20.6)" >/dev/null; done ) &
writer=$!
"$HEATMPC" backup --data-dir "$WORK/data" --to "$WORK/backup.sqlite" > "$WORK/backup.log" 2>&1 ||
  fail "backup while the server runs: $(cat "$WORK/backup.log")"
wait "$writer"
grep -q "integrity checked" "$WORK/backup.log" || fail "backup output: $(cat "$WORK/backup.log")"
[ ! -e "$WORK/backup.sqlite.partial" ] || fail "a partial backup file was left"
left=$(ls "$WORK" | grep -E '^backup\.sqlite.' || true)
[ -z "$left" ] || fail "files left beside the backup: $left"
# A target folder that does not exist is named before anything is copied.
if "$HEATMPC" backup --data-dir "$WORK/data" --to "$WORK/missing/b.sqlite" > "$WORK/missing.log" 2>&1; then
  fail "a backup into a missing folder succeeded"
fi
grep -q "folder '$WORK/missing' of the backup file .* does not exist" "$WORK/missing.log" || fail "missing folder message: $(cat "$WORK/missing.log")"
after=$(rooms_at)
[ "$after" -eq 24 ] || fail "expected 24 stored samples after the writer, got $after"

if "$HEATMPC" backup --data-dir "$WORK/data" --to "$WORK/backup.sqlite" > "$WORK/again.log" 2>&1; then
  fail "a backup overwrote an existing file"
fi
grep -q "never overwrites" "$WORK/again.log" || fail "overwrite message: $(cat "$WORK/again.log")"

# Restore beside a running server is refused by the server's own lock.
if "$HEATMPC" restore --data-dir "$WORK/data" --from "$WORK/backup.sqlite" --replace > "$WORK/busy.log" 2>&1; then
  fail "restore ran beside a server"
fi
grep -q "in use by another heatmpc serve" "$WORK/busy.log" || fail "busy message: $(cat "$WORK/busy.log")"
stop_server

# Over an existing database only with --replace, which keeps the old one.
if "$HEATMPC" restore --data-dir "$WORK/data" --from "$WORK/backup.sqlite" > "$WORK/exists.log" 2>&1; then
  fail "restore replaced a database without --replace"
fi
grep -q -- "--replace" "$WORK/exists.log" || fail "exists message: $(cat "$WORK/exists.log")"
"$HEATMPC" restore --data-dir "$WORK/data" --from "$WORK/backup.sqlite" --replace > "$WORK/restore.log" 2>&1 ||
  fail "restore: $(cat "$WORK/restore.log")"
ls "$WORK/data" | grep -q "heatmpc.sqlite.before-restore-" || fail "the replaced database was not kept"

start_server
restored=$(rooms_at)
# The backup is one consistent snapshot taken while samples 8..23 arrived: it holds the 8
# from before and some prefix of the others, never a torn sample.
[ "$restored" -ge 8 ] && [ "$restored" -le 24 ] || fail "restored server has $restored samples"
api GET "$H/setpoints" >/dev/null
expect_status 200 "setpoints after the restore"
stop_server

# Not a heatmpc database: refused, nothing touched.
echo "not a database" > "$WORK/junk.sqlite"
if "$HEATMPC" restore --data-dir "$WORK/other" --from "$WORK/junk.sqlite" > "$WORK/junk.log" 2>&1; then
  fail "restore accepted a file that is not a database"
fi
grep -q "not an intact SQLite database\|not a heatmpc database\|cannot open" "$WORK/junk.log" ||
  fail "junk message: $(cat "$WORK/junk.log")"
[ ! -e "$WORK/other/heatmpc.sqlite" ] || fail "a database was created from junk"
echo "service_backup: ok ($restored of 24 samples in the snapshot)"
