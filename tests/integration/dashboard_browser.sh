#!/usr/bin/env bash
# Browser test of the dashboard: starts the real server in demo mode on a free loopback
# port with a temporary data folder and a known token, and a second server that needs a
# token for reads too (--read-token-file), then drives web-static/ in headless Chromium
# (tests/browser/dashboard.test.mjs). Usage: dashboard_browser.sh path/to/heatmpc
# Screenshots: build/artifacts/dashboard.png and dashboard-phone.png (next to build/bin).
set -euo pipefail
bin=$(realpath "${1:?usage: dashboard_browser.sh path/to/heatmpc}")
root=$(cd "$(dirname "$0")/../.." && pwd)
artifacts=${HEATMPC_ARTIFACTS:-$(dirname "$(dirname "$bin")")/artifacts}

for need in node /usr/bin/chromium; do
  command -v "$need" >/dev/null || { echo "FAIL: $need missing: run scripts/install-deps.sh"; exit 1; }
done
[ -d "$root/node_modules/playwright-core" ] || { echo "FAIL: node_modules missing: run scripts/install-deps.sh"; exit 1; }

work=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do
    if kill -0 "$pid" 2>/dev/null; then
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
  done
  rm -rf "$work"
}
trap cleanup EXIT INT TERM

free_port() { node -e "const s=require('net').createServer().listen(0,'127.0.0.1',()=>{console.log(s.address().port);s.close()})"; }
random_token() { echo "$1-$(od -An -N8 -tx8 /dev/urandom | tr -d ' ')"; }

# start NAME URL ARGS...: runs `heatmpc serve ARGS` in the background, waits for its health.
start() {
  local name=$1 url=$2; shift 2
  "$bin" serve "$@" >"$work/$name.log" 2>&1 &
  pids+=($!)
  local pid=$!
  for _ in $(seq 120); do
    if ! kill -0 "$pid" 2>/dev/null; then break; fi
    if curl -fsS "$url/api/v1/health" >/dev/null 2>&1; then return 0; fi
    sleep 0.5
  done
  echo "FAIL: the $name server did not answer $url/api/v1/health; its log:"
  sed "s/^/  $name: /" "$work/$name.log"
  exit 1
}

cd "$root"
token=$(random_token browser-test)
port=$(free_port)
url="http://127.0.0.1:$port"
HEATMPC_TOKEN="$token" start demo "$url" --demo --listen "127.0.0.1:$port" --data-dir "$work/demo"

read_token=$(random_token read-test)
printf '%s\n' "$read_token" >"$work/read-token"
read_port=$(free_port)
read_url="http://127.0.0.1:$read_port"
HEATMPC_TOKEN=$(random_token write) start read "$read_url" --listen "127.0.0.1:$read_port" \
  --data-dir "$work/read" --read-token-file "$work/read-token"

page=$(curl -fsS "$url/") && grep -q '/static/app.js' <<<"$page" || { echo "FAIL: GET / does not serve web-static/index.html"; exit 1; }
curl -fsS -o /dev/null "$url/vendor/uplot/uPlot.iife.min.js" ||
  { echo "FAIL: GET /vendor/uplot/uPlot.iife.min.js (node_modules/uplot/dist/) is not served"; exit 1; }
[ "$(curl -s -o /dev/null -w '%{http_code}' "$read_url/api/v1/houses")" = 401 ] ||
  { echo "FAIL: the --read-token-file server answers reads without a token"; exit 1; }

status=0
HEATMPC_URL="$url" HEATMPC_TOKEN="$token" HEATMPC_READ_URL="$read_url" HEATMPC_READ_TOKEN="$read_token" \
  HEATMPC_ARTIFACTS="$artifacts" timeout 400 node "$root/tests/browser/dashboard.test.mjs" || status=$?
if [ "$status" -ne 0 ]; then
  for name in demo read; do
    echo "$name server log (last 30 lines):"
    tail -n 30 "$work/$name.log" | sed "s/^/  $name: /"
  done
fi
exit "$status"
