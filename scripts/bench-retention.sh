#!/usr/bin/env bash
# Database growth per house-year with retention, fsyncs per slot, and year-long history
# queries (docs/service.md, "Retention").
#
#   bash scripts/bench-retention.sh [path/to/heatmpc] [DAYS] [RUN_RETENTION_DAYS] [RETENTION_DAYS]
#
# 1. `heatmpc serve --replay --retention-days RUN_RETENTION_DAYS` (default 1, so a short
#    run already thins) in a temporary folder, driven by `heatmpc simulate --via-http
#    --days DAYS` (default 3: the plant simulator, the real control loop, every slot through
#    the real store), under `strace -f -c` for the fsyncs.
# 2. A restart lets thinning finish; then the bytes of each table (SQLite's dbstat), split
#    into what lives for the window (samples, setpoints, loop states, plans, events, raw
#    history points: bytes per raw day), the thinned history (bytes per thinned day), and
#    what is kept for ever (forecasts, references, settings: bytes per simulated day).
# 3. Per house-year at RETENTION_DAYS (default 30): RETENTION_DAYS raw days + the rest of
#    the year thinned + 365 days of what is kept.
# 4. The thinned days are copied back in time (SQL, shifted by whole days) until the house
#    has a year of history, and a year-long GET .../history and GET .../kpis are timed
#    (median of 7 runs, curl's time_total).
# A build without retention (no series_quarters table) reports its bytes per day x 365.
# Needs sqlite3, strace, curl, jq. Prints one JSON object.
set -euo pipefail
HEATMPC=${1:-build/bin/heatmpc}
DAYS=${2:-3}
RUN_RETENTION=${3:-1}
RETENTION=${4:-30}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/heatmpc-bench-retention.XXXXXX")
PID=""
cleanup() {
  if [ -n "$PID" ] && kill -0 "$PID" 2>/dev/null; then kill -TERM "$PID"; wait "$PID" || true; fi
  rm -rf "$WORK"
}
trap cleanup EXIT
export HEATMPC_TOKEN=bench-$$
DB="$WORK/data/heatmpc.sqlite"

start() { # start [strace]
  : > "$WORK/server.log"
  local cmd=("$HEATMPC" serve --listen 127.0.0.1:0 --data-dir "$WORK/data" --replay
             --retention-days "$RUN_RETENTION")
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
newest=$(sqlite3 "$DB" "SELECT MAX(time_s) FROM setpoints")
has_quarters=$(sqlite3 "$DB" "SELECT COUNT(*) FROM sqlite_master WHERE name = 'series_quarters'")
for _ in $(seq 1 600); do
  [ "$has_quarters" = 0 ] && break
  oldest=$(sqlite3 "$DB" "SELECT COALESCE(MIN(time_s), $newest) FROM measurements")
  [ $((newest - oldest)) -le $(((RUN_RETENTION + 1) * 86400)) ] && break
  sleep 0.5
done
stop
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
bytes() { sqlite3 "$DB" "SELECT COALESCE(SUM(pgsize), 0) FROM dbstat WHERE name IN ($1)"; }
windowed=$(bytes "'measurements','setpoints','loop_states','plans','events','events_by_house_kind_time','series_points'")
quarters=$(bytes "'series_quarters'")
all=$(bytes "SELECT name FROM dbstat")
kept=$((all - windowed - quarters))
per_raw_day=$((windowed / raw_days))
per_thinned_day=$((quarters / thinned_days))
per_day_kept=$((kept / DAYS))
year_bytes=$((RETENTION * per_raw_day + (365 - RETENTION) * per_thinned_day + 365 * per_day_kept))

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
  --argjson thinned "$thinned_days" --argjson per_raw "$per_raw_day" \
  --argjson per_thinned "$per_thinned_day" --argjson per_kept "$per_day_kept" \
  --argjson year "$year_bytes" --argjson tables "$tables" \
  --argjson points "$points" --arg h1 "$history_ms" --arg h4 "$four_ms" --arg k "$kpis_ms" \
  '{simulated_days: $days, run_retention_days: $run_retention, slots: $slots,
    fsyncs: $fsyncs, fsyncs_per_slot: (($fsyncs / $slots * 100 | round) / 100),
    raw_days: $raw_days, thinned_days: $thinned, bytes_per_raw_day: $per_raw,
    bytes_per_thinned_day: $per_thinned, bytes_per_day_kept: $per_kept,
    retention_days: $retention, mb_per_house_year: (($year / 1e6 * 10 | round) / 10),
    tables_bytes: $tables,
    year_history_points: $points, year_history_one_series_ms: ($h1 | tonumber),
    year_history_four_series_ms: ($h4 | tonumber), year_kpis_ms: ($k | tonumber)}'
