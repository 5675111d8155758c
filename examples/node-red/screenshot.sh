#!/usr/bin/env bash
# Starts heatmpc (demo) and Node-RED with flow.json, and saves the editor's picture of the
# flow to docs/node-red-flow.png. Usage: bash examples/node-red/screenshot.sh [build/bin/heatmpc]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${1:-$root/build/bin/heatmpc}
work=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$work"' EXIT
port() { node -e "const s=require('net').createServer().listen(0,'127.0.0.1',()=>{console.log(s.address().port);s.close()})"; }
heatmpc_port=$(port)
red_port=$(port)
HEATMPC_TOKEN=screenshot "$bin" serve --listen "127.0.0.1:$heatmpc_port" --data-dir "$work/data" --demo \
  > "$work/heatmpc.log" 2>&1 &
pids+=("$!")
mkdir -p "$work/red"
cp "$root/examples/node-red/flow.json" "$work/red/flows.json"
echo "module.exports = { uiHost: '127.0.0.1', uiPort: $red_port, flowFile: 'flows.json', credentialSecret: false, telemetry: { enabled: false }, editorTheme: { tours: false } };" \
  > "$work/red/settings.js"
sleep 3
HEATMPC_URL=http://127.0.0.1:$heatmpc_port HEATMPC_TOKEN=screenshot \
  "$root/node_modules/.bin/node-red" --userDir "$work/red" --settings "$work/red/settings.js" \
  > "$work/red.log" 2>&1 &
pids+=("$!")
for _ in $(seq 1 300); do grep -q 'Started flows' "$work/red.log" && break; sleep 0.1; done
node "$root/examples/node-red/screenshot.mjs" "http://127.0.0.1:$red_port/" "$root/docs/node-red-flow.png"
