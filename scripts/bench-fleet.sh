#!/usr/bin/env bash
# Fleet load on one server (docs/scaling.md):
#   1. starts `heatmpc serve --replay` on a fresh data folder and runs `heatmpc bench fleet`
#      against it: HOUSES houses created through the API, SLOTS slots of house time, each
#      lasting SLOT_S real seconds (900: real time), CLIENTS keep-alive client threads,
#      DASHBOARDS dashboard users; prints its JSON report (latencies, late steps, 503s, RSS
#      per house, CPU per step);
#   2. stops the server (SIGTERM) and starts it again on the same folder: the start-up time
#      with HOUSES houses stored (until /api/v1/health answers) and the RSS after it.
# Usage: HOUSES=1000 SLOT_S=60 SLOTS=8 [START=2021-01-03T23:45:00Z] bash scripts/bench-fleet.sh [build/bin/heatmpc]
# KEEP=DIR keeps the data folder in DIR (reused: the houses exist, only the restart is timed
# when RESTART_ONLY=1).
set -euo pipefail
cd "$(dirname "$0")/.."
HEATMPC=${1:-build/bin/heatmpc}
HOUSES=${HOUSES:-100} SLOT_S=${SLOT_S:-60} SLOTS=${SLOTS:-4} CLIENTS=${CLIENTS:-16}
DASHBOARDS=${DASHBOARDS:-2} HTTP_THREADS=${HTTP_THREADS:-64} STEP_WORKERS=${STEP_WORKERS:-2}
MAX_QUEUED_STEPS=${MAX_QUEUED_STEPS:-16} START=${START:-2021-01-03T23:45:00Z}
WORK=$(mktemp -d)
DATA=${KEEP:-$WORK/data}
export HEATMPC_TOKEN=bench-$$
PID=""
trap '[ -n "$PID" ] && kill -9 $PID 2>/dev/null; wait 2>/dev/null; rm -rf "$WORK"' EXIT

start_server() {
  "$HEATMPC" serve --replay --listen 127.0.0.1:0 --data-dir "$DATA" --log-level warn \
    --http-threads "$HTTP_THREADS" --step-workers "$STEP_WORKERS" \
    --max-queued-steps "$MAX_QUEUED_STEPS" >>"$WORK/log" 2>&1 &
  PID=$!
  PORT=""
  # --log-level warn hides the "listening" line: find the port from the socket table.
  for _ in $(seq 6000); do
    PORT=$(ss -ltnp 2>/dev/null | grep "pid=$PID," | grep -o '127.0.0.1:[0-9]*' | head -1 | cut -d: -f2) || true
    [ -n "$PORT" ] && curl -sf "http://127.0.0.1:$PORT/api/v1/health" >/dev/null && return 0
    kill -0 $PID 2>/dev/null || { cat "$WORK/log"; exit 1; }
    sleep 0.05
  done
  echo "the server did not answer health in 300 s" >&2; exit 1
}

echo "== machine: $(nproc) cores; uptime: $(uptime)"
if [ "${RESTART_ONLY:-0}" != 1 ]; then
  start_server
  echo "== $HOUSES houses, $SLOTS slots of ${SLOT_S} s, $CLIENTS clients, $DASHBOARDS dashboards"
  "$HEATMPC" bench fleet --port "$PORT" --token "$HEATMPC_TOKEN" --houses "$HOUSES" \
    --slots "$SLOTS" --slot-s "$SLOT_S" --clients "$CLIENTS" --dashboards "$DASHBOARDS" \
    --start "$START" --server-pid "$PID" || echo "bench fleet exited $?"
  kill -TERM $PID; wait $PID || true; PID=""
fi
echo "== restart with $(du -sh "$DATA" | cut -f1) of data"
T0=$(date +%s.%N)
start_server
T1=$(date +%s.%N)
RSS=$(awk '/VmRSS/ {print $2}' /proc/$PID/status)
HOUSES_SERVED=$(curl -sf "http://127.0.0.1:$PORT/api/v1/houses" | grep -o '"id"' | wc -l)
printf '{"restart_to_health_s": %.2f, "houses_served": %d, "server_rss_mib_after_restart": %.1f}\n' \
  "$(echo "$T1 - $T0" | bc)" "$HOUSES_SERVED" "$(echo "$RSS / 1024" | bc -l)"
echo "== uptime at end: $(uptime)"
