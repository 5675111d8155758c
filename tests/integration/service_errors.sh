#!/usr/bin/env bash
# Every docs/api.md error class, each leaving the stored data unchanged.
source "$(dirname "$0")/common.bash"
start_server --max-body-bytes 20000 --max-samples 3

api POST "$H/measurements" "$(sample "$T0" 20.0)" >/dev/null; expect_status 200 "baseline"
count() { api GET "$H/history?series=room_temperature_c.0.1" | jq '.series["room_temperature_c.0.1"] | length'; }
n0=$(count)
check() { # check CODE FIELD METHOD PATH BODY [content-type]
  local code=$1 field=$2 method=$3 path=$4 body=$5 type=${6:-application/json}
  curl -s -o "$WORK/body" -w '%{http_code}' -X "$method" -H "Authorization: Bearer $HEATMPC_TOKEN" \
    -H "Content-Type: $type" --data-binary "$body" "$BASE$path" > "$WORK/status"
  expect_status "$code" "$method $path $body"
  jq -e '.error.code and .error.message' "$WORK/body" >/dev/null || fail "error shape: $(cat "$WORK/body")"
  if [ -n "$field" ]; then
    [ "$(jq -r .error.field "$WORK/body")" = "$field" ] || fail "field $(jq -r .error.field "$WORK/body"), expected $field"
  fi
}
t1=$(iso $((T0 + 900)))
check 400 "" POST "$H/measurements" '{"time": "2021-01-04T00:15:00Z",'
check 400 "" POST "$H/measurements" '{"time": "2021-01-04T00:15:00Z", "outdoor_temperature_c": NaN}'
check 415 "" POST "$H/measurements" "$(sample $((T0 + 900)) 20)" text/plain
check 422 "/outdoor_temperature_c" POST "$H/measurements" "{\"time\":\"$t1\",\"outdoor_temperature_c\":\"cold\"}"
check 422 "/room_temperatures_c/0.1" POST "$H/measurements" "{\"time\":\"$t1\",\"room_temperatures_c\":{\"0.1\":400}}"
check 422 "/room_temperatures_c/9.9" POST "$H/measurements" "{\"time\":\"$t1\",\"room_temperatures_c\":{\"9.9\":20}}"
check 400 "" POST "$H/measurements" "{\"time\":\"$t1\",\"outdoor_temperature_c\":1e999}"
check 422 "/time" POST "$H/measurements" '{"time":"2400-01-01T00:00:00Z"}'
check 422 "/time" POST "$H/measurements" '{"time":"yesterday"}'
check 422 "/samples/1/time" POST "$H/measurements" "{\"samples\":[{\"time\":\"$t1\"},{\"time\":\"2020-01-01T00:00:00Z\"}]}"
check 422 "/colour" POST "$H/measurements" "{\"time\":\"$t1\",\"colour\":1}"
check 413 "/samples" POST "$H/measurements" "{\"samples\":[{\"time\":\"$t1\"},{\"time\":\"$t1\"},{\"time\":\"$t1\"},{\"time\":\"$t1\"}]}"
big=$(printf '{"time":"%s","pad":"%025000d"}' "$t1" 0)
check 413 "" POST "$H/measurements" "$big"
check 404 "" POST "/api/v1/houses/nope/measurements" "$(sample $((T0 + 900)) 20)"
check 404 "" GET "/api/v1/nothing" ""
check 422 "/rooms/0.1" PUT "$H/references" '{"rooms":{"0.1":35}}'
check 422 "/rooms/7.7" PUT "$H/references" '{"rooms":{"0.2":22,"7.7":21}}'
check 422 "/points/1/time" PUT "$H/forecasts/prices" "{\"points\":[{\"time\":\"$t1\",\"price_dkk_per_kwh\":1},{\"time\":\"$t1\",\"price_dkk_per_kwh\":1}]}"
check 409 "" POST "$H/control/step" "{\"time\":\"$(iso "$T0")\"}"
check 409 "/id" POST "/api/v1/houses" "$(jq -c . "$(dirname "$0")/../../houses/bk2020.json")"
check 422 "/id" POST "/api/v1/houses" "$(jq -c '.id = "bad id!"' "$(dirname "$0")/../../houses/bk2020.json")"
api POST "/api/v1/houses" "$(jq -c '.id = "second"' "$(dirname "$0")/../../houses/bk2020.json")" >/dev/null; expect_status 201 "create a house"
api GET "/api/v1/houses" | jq -e 'length == 2' >/dev/null || fail "house list"
check 422 "series" GET "$H/history?series=bogus" ""
[ "$(count)" = "$n0" ] || fail "an invalid request changed history ($n0 -> $(count))"
[ "$(api GET "$H/references" | jq '.rooms["0.2"]')" = 21 ] || fail "a refused reference PUT changed references"
# No body at all (curl -X POST sends neither Content-Length nor Content-Type) is the empty
# body: the fit's fields are all optional, so it reaches the fit's own checks; a step
# needs its time and says the body is empty.
no_body() { # no_body CODE ERROR_CODE PATH
  curl -s -o "$WORK/body" -w '%{http_code}' -X POST -H "Authorization: Bearer $HEATMPC_TOKEN" \
    "$BASE$3" > "$WORK/status"
  expect_status "$1" "POST $3 without a body"
  [ "$(jq -r .error.code "$WORK/body")" = "$2" ] || fail "POST $3 without a body: $(cat "$WORK/body")"
}
no_body 422 history_too_short "$H/model/fits"
no_body 400 empty_body "$H/control/step"
# A sample posted again at the same time replaces it (not an error).
api POST "$H/measurements" "$(sample "$T0" 19.0)" >/dev/null; expect_status 200 "replace"
[ "$(api GET "$H/history?series=room_temperature_c.0.1" | jq '.series["room_temperature_c.0.1"][0][1]')" = 19 ] || fail "replace"
# Offsets are accepted and normalised to UTC.
api POST "$H/measurements" '{"time":"2021-01-04T01:20:00+01:00","outdoor_temperature_c":2}' >/dev/null
api GET "$H/history?series=outdoor_temperature_c" | jq -e '.series.outdoor_temperature_c | map(.[0]) | index("2021-01-04T00:20:00Z")' >/dev/null || fail "offset"
echo "service_errors: ok"
