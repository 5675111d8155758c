#!/usr/bin/env bash
# Browser test of the dashboard: starts the real server in demo mode on a free loopback
# port with a temporary data folder and a known token, then drives web-static/ in headless
# Chromium (tests/browser/dashboard.test.mjs). Usage: dashboard_browser.sh path/to/heatmpc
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
server_pid=""
cleanup() {
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then
    kill "$server_pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$server_pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$server_pid" 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT INT TERM

port=$(node -e "const s=require('net').createServer().listen(0,'127.0.0.1',()=>{console.log(s.address().port);s.close()})")
token="browser-test-$(od -An -N8 -tx8 /dev/urandom | tr -d ' ')"
url="http://127.0.0.1:$port"

cd "$root"
HEATMPC_TOKEN="$token" "$bin" serve --demo --listen "127.0.0.1:$port" --data-dir "$work/data" \
  >"$work/server.log" 2>&1 &
server_pid=$!

up=""
for _ in $(seq 120); do
  if ! kill -0 "$server_pid" 2>/dev/null; then break; fi
  if curl -fsS "$url/api/v1/health" >/dev/null 2>&1; then up=1; break; fi
  sleep 0.5
done
if [ -z "$up" ]; then
  echo "FAIL: the server did not answer $url/api/v1/health; its log:"
  sed 's/^/  server: /' "$work/server.log"
  exit 1
fi
page=$(curl -fsS "$url/") && grep -q '/static/app.js' <<<"$page" || { echo "FAIL: GET / does not serve web-static/index.html"; exit 1; }
curl -fsS -o /dev/null "$url/vendor/uplot/uPlot.iife.min.js" ||
  { echo "FAIL: GET /vendor/uplot/uPlot.iife.min.js (node_modules/uplot/dist/) is not served"; exit 1; }

status=0
HEATMPC_URL="$url" HEATMPC_TOKEN="$token" HEATMPC_ARTIFACTS="$artifacts" \
  timeout 400 node "$root/tests/browser/dashboard.test.mjs" || status=$?
if [ "$status" -ne 0 ]; then
  echo "server log (last 40 lines):"
  tail -n 40 "$work/server.log" | sed 's/^/  server: /'
fi
exit "$status"
