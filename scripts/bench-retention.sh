#!/usr/bin/env bash
# Database growth per house-year with retention, fsyncs per slot, and year-long history
# queries (docs/service.md, "Retention").
#
#   bash scripts/bench-retention.sh [path/to/heatmpc] [DAYS] [RUN_RETENTION_DAYS] [RETENTION_DAYS]
#
# 1. `heatmpc serve --replay --retention-days RUN_RETENTION_DAYS` (default 1, so a short
#    run already thins) in a temporary folder, driven by `heatmpc simulate --via-http
#    --days DAYS` (default 10: the plant simulator, the real control loop, every slot through
#    the real store), under `strace -f -c` for the fsyncs.
# 2. A restart lets thinning finish; then SQLite's dbstat gives the bytes of each table:
#    per loop snapshot and plan, per day of raw points, of samples + setpoints + events, of
#    thinned history, and of what grows for ever (forecasts, references).
# 3. Per house-year at RETENTION_DAYS (default 30), from those: what the service keeps
#    (docs/service.md, "Retention") after a year.
# 4. The thinned days are copied back in time (SQL, shifted by whole days) until the house
#    has a year of history, and a year-long GET .../history and GET .../kpis are timed
#    (median of 7 runs, curl's time_total).
# A build without retention (no series_quarters table) reports its bytes per day x 365.
# Needs sqlite3, strace, curl, jq. Prints one JSON object. KEEP=1 keeps the folder.
set -euo pipefail
HEATMPC=${1:-build/bin/heatmpc}
DAYS=${2:-10}
RUN_RETENTION=${3:-1}
RETENTION=${4:-30}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/heatmpc-bench-retention.XXXXXX")
PID=""
cleanup() {
  if [ -n "$PID" ] && kill -0 "$PID" 2>/dev/null; then kill -TERM "$PID"; wait "$PID" || true; fi
  if [ -n "${KEEP-}" ]; then echo "kept $WORK" >&2; else rm -rf "$WORK"; fi
}
trap cleanup EXIT
export HEATMPC_TOKEN=bench-$$
DB="$WORK/data/heatmpc.sqlite"

start() { # start [strace]
  [ -f "$WORK/server.log" ] && cat "$WORK/server.log" >> "$WORK/all.log"
  : > "$WORK/server.log"
  local cmd=("$HEATMPC" serve --listen 127.0.0.1:0 --data-dir "$WORK/data" --replay
             --retention-days "$RUN_RETENTION" --retention-interval-s 2)
  if [ "${1-}" = strace ]; then
    strace -f -c -e trace=fsync,fdatasync -o "$WORK/strace" "${cmd[@]}" >>"$WORK/server.log" 2>&1 &
  else
    "${cmd[@]}" >>"$WORK/server.log" 2>&1 &
  fi
  PID=$!
  for _ in $(seq 1 200); do
    BASE=$(grep -o 'listening on http://[0-9.:]*' "$WORK/server.log" | head -1 | sed 's/listening on //') || true
    [ -n "$BASE" ] && return 0
    sleep 0.1
  done
  echo "server did not start: $(cat "$WORK/server.log")" >&2
  exit 1
}
stop() { # under strace, signal the server (strace's child); strace ends with it
  local server
  server=$(pgrep -P "$PID" -x heatmpc || echo "$PID")
  kill -TERM "$server"; wait "$PID" || true; PID=""
}

start strace
sim=$("$HEATMPC" simulate --via-http "$BASE" --days "$DAYS" --seed 1)
stop
slots=$(jq .slots <<<"$sim")
fsyncs=$(awk '$NF=="fsync"||$NF=="fdatasync"{n+=$4} END{print n+0}' "$WORK/strace")

start
# Thinning runs right after start; wait until the oldest raw sample is inside the window.
newest=$(sqlite3 -readonly "$DB" "SELECT MAX(time_s) FROM setpoints")
has_quarters=$(sqlite3 -readonly "$DB" "SELECT COUNT(*) FROM sqlite_master WHERE name = 'series_quarters'")
for _ in $(seq 1 600); do
  [ "$has_quarters" = 0 ] && break
  # Read-only: a read-write client would checkpoint on close and could make the server's
  # thinning transaction wait (it retries at the next --retention-interval-s).
  oldest=$(sqlite3 -readonly "$DB" "SELECT COALESCE(MIN(time_s), $newest) FROM measurements")
  [ $((newest - oldest)) -le $(((RUN_RETENTION + 1) * 86400)) ] && break
  sleep 0.5
done
stop
# Each thinning transaction's time, from its log line ("..., N ms)"): the first server
# already thins while the simulation runs (the window is short), the second finishes.
cat "$WORK/server.log" >> "$WORK/all.log"
thin_ms=$(grep -o "rows deleted, [0-9]* ms" "$WORK/all.log" | awk '{print $3}' | sort -n || true)
thin_count=$(echo "$thin_ms" | grep -c . || true)
thin_max_ms=$(echo "$thin_ms" | tail -1)
thin_median_ms=$(echo "$thin_ms" | sed -n "$(((thin_count + 1) / 2))p")
sqlite3 "$DB" "PRAGMA wal_checkpoint(TRUNCATE)" >/dev/null
file_bytes=$(stat -c %s "$DB")
tables=$(sqlite3 -json "$DB" "SELECT name, SUM(pgsize) AS bytes FROM dbstat GROUP BY name ORDER BY 2 DESC")
if [ "$has_quarters" = 0 ]; then
  # A build without retention: everything stays, so a year is DAYS scaled to 365.
  jq -n --argjson days "$DAYS" --argjson slots "$slots" --argjson fsyncs "$fsyncs" \
    --argjson file "$file_bytes" --argjson tables "$tables" \
    '{simulated_days: $days, retention: false, slots: $slots, fsyncs: $fsyncs,
      fsyncs_per_slot: (($fsyncs / $slots * 100 | round) / 100), file_bytes_after_run: $file,
      mb_per_house_year: (($file / $days * 365 / 1e6 * 10 | round) / 10), tables_bytes: $tables}'
  exit 0
fi
thinned_days=$(sqlite3 "$DB" "SELECT COUNT(DISTINCT day_s) FROM series_quarters")
raw_days=$(sqlite3 "$DB" "SELECT (MAX(time_s) / 86400 - MIN(time_s) / 86400 + 1) FROM setpoints")
q() { sqlite3 "$DB" "$1"; }
bytes() { q "SELECT COALESCE(SUM(pgsize), 0) FROM dbstat WHERE name IN ($1)"; }
used() { q "SELECT COALESCE(SUM(pgsize - unused), 0) FROM dbstat WHERE name IN ($1)"; }
loop_row=$(($(bytes "'loop_states'") / $(q "SELECT COUNT(*) FROM loop_states")))
plan_row=$(($(bytes "'plans'") / $(q "SELECT COUNT(*) FROM plans")))
points_per_day=$(($(bytes "'series_points'") / raw_days))
rows_per_day=$(($(bytes "'measurements','setpoints','events','events_by_house_kind_time'") / raw_days))
per_thinned_day=$(($(bytes "'series_quarters'") / thinned_days))
growing="'forecast_points','forecast_issues','reference_changes','reference_changes_by_house'"
kept_per_day=$(($(used "$growing") / DAYS))
fixed=$(($(bytes "SELECT name FROM dbstat") - $(bytes "'loop_states','plans','series_points','measurements','setpoints','events','events_by_house_kind_time','series_quarters',$growing")))
# A year at RETENTION days: snapshots (every one for a day, then one a day), plans
# likewise, 2 days of raw points, RETENTION days of samples/setpoints/events, the rest of
# the year as quarter-hour means, and what grows for ever.
year_bytes=$(((96 + RETENTION - 1) * loop_row + (24 + RETENTION - 1) * plan_row +
              2 * points_per_day + RETENTION * rows_per_day + (365 - 2) * per_thinned_day +
              365 * kept_per_day + fixed))

# A year of history: copy the thinned days back in time (doubling) until 366 days are covered.
first=$(sqlite3 "$DB" "SELECT MIN(day_s) FROM series_quarters")
while [ $(((newest - first) / 86400)) -lt 366 ]; do
  last=$(sqlite3 "$DB" "SELECT MAX(day_s) FROM series_quarters")
  shift=$((last - first + 86400))
  sqlite3 "$DB" "INSERT OR IGNORE INTO series_quarters SELECT house_id, series, day_s - $shift, quarters FROM series_quarters"
  first=$((first - shift))
done
start
from=$(date -u -d "@$((newest - 365 * 86400))" +%Y-%m-%dT%H:%M:%SZ)
to=$(date -u -d "@$((newest + 900))" +%Y-%m-%dT%H:%M:%SZ)
H=/api/v1/houses/default
time_ms() { # time_ms PATH -> median ms of 7 GETs
  for _ in $(seq 1 7); do
    curl -s -o /dev/null -w '%{time_total}\n' -H "Authorization: Bearer $HEATMPC_TOKEN" "$BASE$1"
  done | sort -n | sed -n 4p | awk '{printf "%.1f", $1 * 1000}'
}
one="$H/history?series=room_temperature_c.0.1&from=$from&to=$to"
points=$(curl -s -H "Authorization: Bearer $HEATMPC_TOKEN" "$BASE$one" | jq '.series["room_temperature_c.0.1"] | length')
history_ms=$(time_ms "$one")
four_ms=$(time_ms "$H/history?series=room_temperature_c.0.1,outdoor_temperature_c,setpoint_supply_temperature_c,heat_pump_electric_power_w&from=$from&to=$to")
kpis_ms=$(time_ms "$H/kpis?from=$from&to=$to")
stop

jq -n --argjson days "$DAYS" --argjson run_retention "$RUN_RETENTION" --argjson retention "$RETENTION" \
  --argjson slots "$slots" --argjson fsyncs "$fsyncs" --argjson raw_days "$raw_days" \
  --argjson thinned "$thinned_days" --argjson loop_row "$loop_row" --argjson plan_row "$plan_row" \
  --argjson points_per_day "$points_per_day" --argjson rows_per_day "$rows_per_day" \
  --argjson per_thinned "$per_thinned_day" --argjson kept "$kept_per_day" --argjson fixed "$fixed" \
  --argjson year "$year_bytes" --argjson tables "$tables" --argjson thin_count "${thin_count:-0}" \
  --argjson thin_median "${thin_median_ms:-0}" --argjson thin_max "${thin_max_ms:-0}" \
  --argjson points "$points" --arg h1 "$history_ms" --arg h4 "$four_ms" --arg k "$kpis_ms" \
  '{simulated_days: $days, run_retention_days: $run_retention, slots: $slots,
    fsyncs: $fsyncs, fsyncs_per_slot: (($fsyncs / $slots * 100 | round) / 100),
    raw_days: $raw_days, thinned_days: $thinned, loop_state_bytes: $loop_row,
    plan_bytes: $plan_row, raw_point_bytes_per_day: $points_per_day,
    sample_setpoint_event_bytes_per_day: $rows_per_day, thinned_bytes_per_day: $per_thinned,
    forecast_reference_bytes_per_day: $kept, fixed_bytes: $fixed,
    thinning_transactions: $thin_count, thinning_median_ms: $thin_median,
    thinning_max_ms: $thin_max,
    retention_days: $retention, mb_per_house_year: (($year / 1e6 * 10 | round) / 10),
    tables_bytes: $tables,
    year_history_points: $points, year_history_one_series_ms: ($h1 | tonumber),
    year_history_four_series_ms: ($h4 | tonumber), year_kpis_ms: ($k | tonumber)}'
