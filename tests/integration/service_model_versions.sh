#!/usr/bin/env bash
# Model versions end to end (docs/identification.md): the plant simulator drives the default
# house through the real server for 16 days; a fit of the last 14 days runs as a job (202,
# polled), stores version 2 with its validation report; activating it makes the house run
# with the fitted parameters; after a restart version 2 is still active; rollback works;
# bad windows are 422 naming the field and store nothing; `heatmpc identify --server-data`
# fits the same stored samples offline; a kill -9 in the middle of a fit changes nothing.
source "$(dirname "$0")/common.bash"
start_server

[ "$(api GET "$H/mode" | jq -r .mode)" = shadow ] || fail "a new house starts in shadow mode"
out=$("$HEATMPC" simulate --via-http "$BASE" --days 16 --seed 2) || fail "simulate --via-http: $out"
api GET "$H/setpoints" | jq -e '.advisory == true' >/dev/null || fail "shadow setpoints not advisory"

# Bad windows: 422 naming the field, no job.
api POST "$H/model/fits" '{"from":"2021-01-01T00:00:00Z","to":"2021-01-02T00:00:00Z"}' >/dev/null
expect_status 422 "too short a window"
jq -e '.error.field == "/from"' "$WORK/body" >/dev/null || fail "field: $(cat "$WORK/body")"
api POST "$H/model/fits" '{"from":"2021-01-10T00:00:00Z","to":"2030-01-01T00:00:00Z"}' >/dev/null
expect_status 422 "a window in the future"
jq -e '.error.field == "/to"' "$WORK/body" >/dev/null || fail "field: $(cat "$WORK/body")"
[ "$(api GET "$H/model/fits" | jq '.jobs | length')" = 0 ] || fail "a refused fit stored a job"

job=$(api POST "$H/model/fits" '{}')
expect_status 202 "POST model/fits"
id=$(jq -r .id <<<"$job")
for _ in $(seq 1 600); do
  state=$(api GET "$H/model/fits/$id" | jq -r .state)
  [ "$state" = queued ] || [ "$state" = running ] || break
  sleep 0.5
done
job=$(api GET "$H/model/fits/$id")
jq -e '.state == "done" and .version == 2' <<<"$job" >/dev/null || fail "fit job: $job"
version=$(api GET "$H/model/versions/2")
jq -e '.origin == "fit" and (.report.rooms | length) == 11 and (.report.parameters | length) > 50' \
  <<<"$version" >/dev/null || fail "version 2: $(jq -c '{origin, accepted, reason}' <<<"$version")"
fitted=$(jq '.house.rooms[0].floor_capacity_j_per_k' <<<"$version")
api PUT "$H/model/active" '{"version":2}' >/dev/null
expect_status 200 "PUT model/active"
api PUT "$H/mode" '{"mode":"active"}' >/dev/null
expect_status 200 "PUT mode"
[ "$(api GET "$H" | jq '.rooms[0].floor_capacity_j_per_k')" = "$fitted" ] ||
  fail "the house does not run with the fitted parameters"
# The house keeps stepping after the switch, with MPC setpoints (no fallback from the switch).
out=$("$HEATMPC" simulate --via-http "$BASE" --days 1 --seed 5) || fail "after the switch: $out"
jq -e '.control_steps == 96' <<<"$out" >/dev/null || fail "steps after the switch: $out"

# heatmpc identify --server-data: refused while the server holds the folder; after it
# stopped, the same fit from the stored samples, a house file and a report.
if "$HEATMPC" identify --server-data "$WORK/data" >/dev/null 2>"$WORK/err"; then
  fail "identify --server-data ran beside the server"
fi
grep -q "model/fits" "$WORK/err" || fail "no hint at the REST fit: $(cat "$WORK/err")"
stop_server
"$HEATMPC" identify --server-data "$WORK/data" --json "$WORK/report.json" \
  --out-house "$WORK/fitted.json" 2>"$WORK/err" || fail "identify --server-data: $(cat "$WORK/err")"
jq -e '(.rooms | length) == 11 and (.source | test("stored samples"))' "$WORK/report.json" \
  >/dev/null || fail "identify --server-data report: $(head -c 300 "$WORK/report.json")"
"$HEATMPC" bench ekf --house "$WORK/fitted.json" --steps 2 >/dev/null || fail "the fitted house does not load"
start_server
models=$(api GET "$H/model/versions")
jq -e '.active_version == 2 and .mode == "active" and (.versions | length) == 2' <<<"$models" \
  >/dev/null || fail "after restart: $(jq -c '{active_version, mode}' <<<"$models")"
[ "$(api GET "$H" | jq '.rooms[0].floor_capacity_j_per_k')" = "$fitted" ] ||
  fail "after restart the fitted parameters are gone"
api GET "$H/setpoints" | jq -e '.advisory == false' >/dev/null || fail "active setpoints advisory"
api PUT "$H/model/active" '{"version":1}' >/dev/null
expect_status 200 "rollback"
[ "$(api GET "$H/model" | jq .active_version)" = 1 ] || fail "rollback did not take"

# DELETE of a running fit stops it (Identify's stop hook): the answer already says
# cancelled, no version was added, the active version and the mode are as before.
cjob=$(api POST "$H/model/fits" '{}')
expect_status 202 "POST model/fits before the cancel"
cid=$(jq -r .id <<<"$cjob")
for _ in $(seq 1 400); do
  [ "$(api GET "$H/model/fits/$cid" | jq -r .state)" = running ] && break
  sleep 0.02
done
[ "$(api GET "$H/model/fits/$cid" | jq -r .state)" = running ] || fail "the fit to cancel never ran"
cancel_start=$(date +%s.%N)
cancelled=$(api DELETE "$H/model/fits/$cid")
cancel_s=$(awk -v a="$cancel_start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.3f", b - a }')
expect_status 200 "DELETE of a running fit"
jq -e '.state == "cancelled" and .version == null' <<<"$cancelled" >/dev/null ||
  fail "DELETE of a running fit: $cancelled"
models=$(api GET "$H/model/versions")
jq -e '.active_version == 1 and .mode == "active" and (.versions | length) == 2' <<<"$models" \
  >/dev/null || fail "after a cancel mid-fit: $(jq -c '{active_version, mode, n: (.versions | length)}' <<<"$models")"

# kill -9 while a fit runs: at the restart the job is failed ("interrupted"), no version was
# added, the active version and the mode are as before.
kjob=$(api POST "$H/model/fits" '{}')
expect_status 202 "POST model/fits before the kill"
kid=$(jq -r .id <<<"$kjob")
for _ in $(seq 1 400); do
  [ "$(api GET "$H/model/fits/$kid" | jq -r .state)" = running ] && break
  sleep 0.05
done
[ "$(api GET "$H/model/fits/$kid" | jq -r .state)" = running ] || fail "the fit never ran"
kill -9 "$SERVER_PID"
wait "$SERVER_PID" 2>/dev/null || true
start_server
killed=$(api GET "$H/model/fits/$kid")
jq -e '.state == "failed" and (.reason | test("interrupted")) and .version == null' <<<"$killed" \
  >/dev/null || fail "the fit killed mid-run: $killed"
models=$(api GET "$H/model/versions")
jq -e '.active_version == 1 and .mode == "active" and (.versions | length) == 2' <<<"$models" \
  >/dev/null || fail "after a kill mid-fit: $(jq -c '{active_version, mode, n: (.versions | length)}' <<<"$models")"
# A fit out of its time budget (time_budget_s, here far too short) is stored as a rejected
# version with the reason; nothing that runs changes.
bjob=$(api POST "$H/model/fits" '{"time_budget_s": 0.001}')
expect_status 202 "POST model/fits with a tiny budget"
bid=$(jq -r .id <<<"$bjob")
for _ in $(seq 1 600); do
  state=$(api GET "$H/model/fits/$bid" | jq -r .state)
  [ "$state" = queued ] || [ "$state" = running ] || break
  sleep 0.2
done
budget=$(api GET "$H/model/fits/$bid")
jq -e '.state == "done" and .version == 3 and .accepted == false and
  (.reason | test("time budget of 0.001 s reached"))' <<<"$budget" >/dev/null ||
  fail "a fit out of time: $budget"
[ "$(api GET "$H/model" | jq .active_version)" = 1 ] || fail "a fit out of time changed the active version"
echo "service_model_versions: ok ($(jq -c '{accepted, reason}' <<<"$job")); DELETE of a running fit answered cancelled in ${cancel_s} s"
