#!/usr/bin/env bash
# Issue 16, item 11: a weekly schedule and an away override set through the real server
# drive the references its control steps use (history reference_c.<room>), bad bodies are
# 422 naming the field and store nothing, and both survive a restart.
source "$(dirname "$0")/common.bash"
start_server

# Monday 2021-01-04: 06:00 and 22:00 Copenhagen time are 05:00 and 21:00 UTC.
schedule='{"rooms":{"0.1":[{"days":["mon","tue","wed","thu","fri"],"time":"06:00","reference_c":21.5},{"days":["mon","tue","wed","thu","fri","sat","sun"],"time":"22:00","reference_c":18}]}}'
api PUT "$H/schedule" "$schedule" >/dev/null
expect_status 200 "PUT schedule"
api PUT "$H/schedule" '{"rooms":{"0.1":[{"days":["mon"],"time":"25:00","reference_c":21}]}}' >/dev/null
expect_status 422 "a bad time of day"
[ "$(jq -r .error.field "$WORK/body")" = "/rooms/0.1/0/time" ] || fail "field: $(cat "$WORK/body")"
api PUT "$H/schedule" '{"rooms":{"9.9":[]}}' >/dev/null
expect_status 422 "an unknown room"
[ "$(jq -r .error.code "$WORK/body")" = "unknown_room" ] || fail "code: $(cat "$WORK/body")"
same=$(jq -n --argjson a "$(api GET "$H/schedule" | jq .rooms)" --argjson b "$schedule" '$a == $b.rooms')
[ "$same" = "true" ] || fail "the refused PUTs changed the schedule: $(cat "$WORK/body")"

put_forecasts "$T0" 30
for h in 4 5; do  # 04:00 and 05:00 UTC: 05:00 and 06:00 local
  api POST "$H/measurements" "$(sample $((T0 + h * 3600)) 20.0)" >/dev/null
  expect_status 200 "sample at hour $h"
done
refs=$(api GET "$H/history?series=reference_c.0.1,reference_c.0.2&from=$(iso "$T0")&to=$(iso $((T0 + 86400)))")
[ "$(echo "$refs" | jq -c '.series["reference_c.0.1"] | map(.[1] * 10 | round)')" = "[180,215]" ] ||
  fail "room 0.1 references: $refs"
[ "$(echo "$refs" | jq -c '.series["reference_c.0.2"] | map(.[1] * 10 | round)')" = "[210,210]" ] ||
  fail "room 0.2 references: $refs"

api PUT "$H/away" "{\"until\":\"$(iso $((T0 + 8 * 3600)))\",\"reference_c\":16.5}" >/dev/null
expect_status 200 "PUT away"
api POST "$H/measurements" "$(sample $((T0 + 6 * 3600)) 20.0)" >/dev/null
[ "$(api GET "$H/references" | jq -c '[.rooms["0.1"], .rooms["1.4"]] | map(. * 10 | round)')" = "[165,165]" ] ||
  fail "away references: $(cat "$WORK/body")"
before=$(api GET "$H/schedule")

stop_server
start_server
[ "$(api GET "$H/schedule")" = "$before" ] || fail "after restart: $(cat "$WORK/body") != $before"
api POST "$H/measurements" "$(sample $((T0 + 7 * 3600)) 20.0)" >/dev/null
expect_status 200 "sample after restart"
last=$(api GET "$H/history?series=reference_c.0.1&from=$(iso $((T0 + 7 * 3600)))&to=$(iso $((T0 + 86400)))" |
  jq -c '.series["reference_c.0.1"] | map(.[1] * 10 | round)')
[ "$last" = "[165]" ] || fail "the away override after the restart: $last"
api DELETE "$H/away" >/dev/null
expect_status 200 "DELETE away"
[ "$(jq -c .away "$WORK/body")" = "null" ] || fail "away after DELETE: $(cat "$WORK/body")"
[ "$(api GET "$H/references" | jq '.rooms["0.1"] * 10 | round')" = "215" ] || fail "after DELETE away: $(cat "$WORK/body")"
stop_server
echo "service_schedule: ok"
