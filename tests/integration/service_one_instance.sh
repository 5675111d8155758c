#!/usr/bin/env bash
# One server per data folder and per port: a second `serve` on the same data folder or the
# same port refuses to start with a message saying why, and the first keeps serving; after
# kill -9 of the first, a restart on the same folder works (the lock dies with the process).
source "$(dirname "$0")/common.bash"
start_server
port=${BASE##*:}

if "$HEATMPC" serve --listen 127.0.0.1:0 --data-dir "$WORK/data" >"$WORK/second.log" 2>&1; then
  fail "a second server on the same data folder started"
fi
grep -q "is in use by another heatmpc serve (pid $SERVER_PID)" "$WORK/second.log" ||
  fail "second server on the data folder: $(cat "$WORK/second.log")"

if "$HEATMPC" serve --listen "127.0.0.1:$port" --data-dir "$WORK/other" >"$WORK/third.log" 2>&1; then
  fail "a second server on the same port started"
fi
grep -q "cannot listen on 127.0.0.1:$port: Address already in use" "$WORK/third.log" ||
  fail "second server on the port: $(cat "$WORK/third.log")"

api GET /api/v1/health >/dev/null
expect_status 200 "the first server still answers"

kill -9 "$SERVER_PID"
wait "$SERVER_PID" 2>/dev/null || true
SERVER_PID=""
start_server
api GET /api/v1/health >/dev/null
expect_status 200 "restart after kill -9 on the same folder"
stop_server
echo "service_one_instance: ok"
