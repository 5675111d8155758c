#!/usr/bin/env bash
# heatmpc bench fleet end to end (docs/scaling.md): houses created through the API, every
# house steps once per slot over real HTTP, dashboards read meanwhile, and the report has
# what the capacity figures are made of. Then, with no room for a waiting step
# (--max-queued-steps 0, one worker) and every house posting at once, each post either
# steps or is refused with 503 overloaded: none is lost, nothing else fails.
source "$(dirname "$0")/common.bash"

start_server --http-threads 32
PORT=${BASE##*:}
"$HEATMPC" bench fleet --port "$PORT" --token "$HEATMPC_TOKEN" --houses 12 --slots 3 \
  --slot-s 2 --clients 4 --dashboards 1 --dashboard-period-s 0.5 --server-pid "$SERVER_PID" \
  >"$WORK/fleet.json" || fail "bench fleet: $(cat "$WORK/fleet.json")"
jq -e '.control_steps == 36 and .errors == 0 and .posts_that_did_not_step == 0' "$WORK/fleet.json" \
  >/dev/null || fail "steps: $(cat "$WORK/fleet.json")"
jq -e '(.per_slot | length) == 3 and .per_slot[1].hourly and .get_setpoints.count == 36
       and .dashboard_gets.count > 0 and .server_rss_kib_per_house > 0
       and .step_cpu_on_worker.hourly_steps >= 12' "$WORK/fleet.json" >/dev/null \
  || fail "report: $(cat "$WORK/fleet.json")"
stop_server

rm -rf "$WORK/data"
start_server --http-threads 32 --step-workers 1 --max-queued-steps 0
PORT=${BASE##*:}
"$HEATMPC" bench fleet --port "$PORT" --token "$HEATMPC_TOKEN" --houses 24 --slots 2 \
  --slot-s 2 --spread 0 --clients 24 --dashboards 0 >"$WORK/overload.json" \
  || fail "bench fleet under overload: $(cat "$WORK/overload.json")"
jq -e '.errors == 0 and .control_steps + .overloaded_503 == 48' "$WORK/overload.json" \
  >/dev/null || fail "overload: $(cat "$WORK/overload.json")"
curl -sf "$BASE/metrics" -H "Authorization: Bearer $HEATMPC_TOKEN" >"$WORK/metrics.txt"
REFUSED=$(awk '/^heatmpc_overload_refusals_total / {print $2}' "$WORK/metrics.txt")
[ "$REFUSED" = "$(jq .overloaded_503 "$WORK/overload.json")" ] \
  || fail "/metrics counts ${REFUSED:-no} refusals, the fleet saw $(jq .overloaded_503 "$WORK/overload.json")"
echo "PASS: fleet of 12 houses x 3 slots; under overload $(jq .overloaded_503 "$WORK/overload.json") posts refused with 503, none lost"
