#!/usr/bin/env bash
# Server benchmarks on loopback (docs/service.md, "Benchmarks"):
#   1. GET .../setpoints with wrk, 100 connections: throughput and p99
#   2. POST .../measurements inside one slot (no control step), wrk, 8 connections
#   3. many houses through one server: `heatmpc bench server` drives N houses x D days
#      from the plant simulator over HTTP (HOUSES, DAYS, PARALLEL env vars)
# Usage: bash scripts/bench-server.sh [build/bin/heatmpc]
set -euo pipefail
cd "$(dirname "$0")/.."
HEATMPC=${1:-build/bin/heatmpc}
HOUSES=${HOUSES:-100} HTTP_THREADS=${HTTP_THREADS:-128} DAYS=${DAYS:-1} PARALLEL=${PARALLEL:-4} DURATION=${DURATION:-10s}
WORK=$(mktemp -d)
export HEATMPC_TOKEN=bench-$$
PID=""
trap '[ -n "$PID" ] && kill -9 $PID 2>/dev/null; wait 2>/dev/null; rm -rf "$WORK"' EXIT
"$HEATMPC" serve --replay --listen 127.0.0.1:0 --data-dir "$WORK/data" --log-level warn --http-threads ${HTTP_THREADS:-128} >"$WORK/log" 2>&1 &
PID=$!
# --log-level warn hides the "listening" line: find the port from /proc.
for _ in $(seq 50); do
  PORT=$(ss -ltnp 2>/dev/null | grep "pid=$PID," | grep -o '127.0.0.1:[0-9]*' | head -1 | cut -d: -f2) || true
  [ -n "${PORT:-}" ] && break; sleep 0.1
done
BASE=http://127.0.0.1:$PORT
H=$BASE/api/v1/houses/default
curl -sf -X POST -H "Authorization: Bearer $HEATMPC_TOKEN" -H 'Content-Type: application/json' \
  -d '{"time":"2021-01-04T00:00:00Z","room_temperatures_c":{"0.1":20.5}}' "$H/measurements" >/dev/null
echo "== GET setpoints, 100 connections, $DURATION"
wrk -t2 -c100 -d"$DURATION" --latency "$H/setpoints" | grep -E "Requests/sec|Latency|99%|50%"
cat > "$WORK/post.lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
wrk.headers["Authorization"] = "Bearer $HEATMPC_TOKEN"
local n = 0
request = function()
  n = n + 1
  -- times inside the slot 00:00-00:15 (already stepped): stored, no control step
  local s = string.format('{"time":"2021-01-04T00:%02d:%02dZ","room_temperatures_c":{"0.1":20.%d},"outdoor_temperature_c":1.0}', math.floor(n / 60) % 15, n % 60, n % 10)
  return wrk.format(nil, nil, nil, s)
end
LUA
echo "== POST measurements (no control step), 8 connections, $DURATION"
wrk -t2 -c8 -d"$DURATION" --latency -s "$WORK/post.lua" "$H/measurements" | grep -E "Requests/sec|Latency|99%|50%|Non-2xx"
echo "== $HOUSES houses x $DAYS day(s), closed loop through the server, $PARALLEL clients"
"$HEATMPC" bench server --port "$PORT" --token "$HEATMPC_TOKEN" --houses "$HOUSES" --days "$DAYS" --parallel "$PARALLEL"
