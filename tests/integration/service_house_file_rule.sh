#!/usr/bin/env bash
# The --house rule is explicit: restarting with an edited house file for a stored house is
# refused with a message saying what to do, --replace-stored-houses replaces it (history
# kept), and the same file starts as before.
source "$(dirname "$0")/common.bash"
root=$(cd "$(dirname "$0")/../.." && pwd)
cp "$root/houses/bk2020.json" "$WORK/house.json"
start_server --house "$WORK/house.json"
api POST "$H/measurements" "$(sample "$T0" 20.5)" >/dev/null
expect_status 200 "a sample"
stop_server
start_server --house "$WORK/house.json"  # the same file: fine
stop_server

jq '.name = "Edited house"' "$WORK/house.json" > "$WORK/edited.json"
if "$HEATMPC" serve --replay --listen 127.0.0.1:0 --data-dir "$WORK/data" --house "$WORK/edited.json" \
     >"$WORK/refused.log" 2>&1; then
  fail "an edited house file for a stored house started silently"
fi
grep -q "is stored with a different house file than $WORK/edited.json: start with --replace-stored-houses" \
  "$WORK/refused.log" || fail "refusal message: $(cat "$WORK/refused.log")"

start_server --house "$WORK/edited.json" --replace-stored-houses
grep -q "stored file replaced by $WORK/edited.json" "$WORK/server.log" || fail "no replacement log"
[ "$(api GET "$H" | jq -r .name)" = "Edited house" ] || fail "the stored file was not replaced"
n=$(api GET "$H/history?series=room_temperature_c.0.1" | jq '.series["room_temperature_c.0.1"] | length')
[ "$n" = 1 ] || fail "history lost on replacement ($n points)"
stop_server
echo "service_house_file_rule: ok"
