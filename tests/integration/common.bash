# Shared by tests/integration/service_*.sh: start the real server on a free loopback port in
# a temporary data folder, talk to it with curl + jq, and always kill it on exit.
set -euo pipefail
HEATMPC=${1:?usage: $0 path/to/heatmpc}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/heatmpc-it.XXXXXX")
export HEATMPC_TOKEN=${HEATMPC_TOKEN:-it-token-$$}
SERVER_PID=""
BASE=""

cleanup() {
  if [ -n "$SERVER_PID" ] && kill -0 "$SERVER_PID" 2>/dev/null; then kill -9 "$SERVER_PID" 2>/dev/null || true; wait "$SERVER_PID" 2>/dev/null || true; fi
  rm -rf "$WORK"
}
trap cleanup EXIT

fail() { echo "FAIL: $*" >&2; [ -f "$WORK/server.log" ] && tail -20 "$WORK/server.log" >&2; exit 1; }

# start_server [extra serve args...]: port 0 lets the kernel pick; the log says which. The
# tests drive houses through 2021 (--replay); start_strict_server refuses such old data.
start_server() { start_strict_server --replay "$@"; }
start_strict_server() {
  : > "$WORK/server.log"
  "$HEATMPC" serve --listen 127.0.0.1:0 --data-dir "$WORK/data" "$@" >>"$WORK/server.log" 2>&1 &
  SERVER_PID=$!
  for _ in $(seq 1 100); do
    local url
    url=$(grep -o 'listening on http://[0-9.:]*' "$WORK/server.log" | head -1 | sed 's/listening on //') || true
    if [ -n "$url" ]; then BASE=$url; return 0; fi
    kill -0 "$SERVER_PID" 2>/dev/null || fail "server exited: $(cat "$WORK/server.log")"
    sleep 0.1
  done
  fail "server did not start"
}

stop_server() {
  kill -TERM "$SERVER_PID"
  wait "$SERVER_PID" || fail "server exit status $? after SIGTERM"
  SERVER_PID=""
}

# api METHOD PATH [BODY]: prints the body; the status lands in $WORK/status.
api() {
  local method=$1 path=$2 body=${3-}
  local args=(-s -o "$WORK/body" -w '%{http_code}' -X "$method" -H "Authorization: Bearer $HEATMPC_TOKEN")
  if [ -n "$body" ]; then args+=(-H 'Content-Type: application/json' --data-binary "$body"); fi
  curl "${args[@]}" "$BASE$path" > "$WORK/status"
  cat "$WORK/body"
}
status() { cat "$WORK/status"; }
expect_status() { # expect_status CODE description
  [ "$(status)" = "$1" ] || fail "$2: expected HTTP $1, got $(status): $(cat "$WORK/body")"
}

H=/api/v1/houses/default

# iso T: seconds since the epoch -> ISO-8601 UTC.
iso() { date -u -d "@$1" +%Y-%m-%dT%H:%M:%SZ; }
T0=1609718400  # 2021-01-04T00:00:00Z

sample() { # sample TIME_S ROOM_TEMP_C
  printf '{"time":"%s","room_temperatures_c":{"0.1":%s,"0.2":%s,"0.3":%s,"0.4":%s,"0.5":%s,"0.6":%s,"0.7":%s,"1.1":%s,"1.2":%s,"1.3":%s,"1.4":%s},"outdoor_temperature_c":1.5,"solar_irradiance_w_m2":0,"heat_pump_electric_power_w":800,"pv_power_w":0}' \
    "$(iso "$1")" "$2" "$2" "$2" "$2" "$2" "$2" "$2" "$2" "$2" "$2" "$2"
}

put_forecasts() { # put_forecasts FROM_S HOURS
  local from=$1 hours=$2 w="" p=""
  for h in $(seq 0 $((hours - 1))); do
    local t; t=$(iso $((from + h * 3600)))
    w+="${w:+,}{\"time\":\"$t\",\"outdoor_temperature_c\":1.0,\"solar_irradiance_w_m2\":0}"
    p+="${p:+,}{\"time\":\"$t\",\"price_dkk_per_kwh\":0.$(( (h % 9) + 1 ))}"
  done
  api PUT "$H/forecasts/weather" "{\"issued_at\":\"$(iso "$from")\",\"points\":[$w]}" >/dev/null
  expect_status 200 "PUT weather"
  api PUT "$H/forecasts/prices" "{\"points\":[$p]}" >/dev/null
  expect_status 200 "PUT prices"
}
