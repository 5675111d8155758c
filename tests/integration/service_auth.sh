#!/usr/bin/env bash
# Writes without the token are refused and change nothing; a created token file is 0600;
# a configured read token closes API reads but not the dashboard's files; non-loopback
# needs --allow-remote.
source "$(dirname "$0")/common.bash"
unset HEATMPC_TOKEN
start_server
token_file="$WORK/data/token"
[ "$(stat -c %a "$token_file")" = 600 ] || fail "token file mode $(stat -c %a "$token_file")"
grep -q "created a write token in $token_file" "$WORK/server.log" || fail "token path not printed"
HEATMPC_TOKEN=$(cat "$token_file")
code() { curl -s -o /dev/null -w '%{http_code}' "$@"; }
body=$(sample "$T0" 20)
[ "$(code -X POST -H 'Content-Type: application/json' -d "$body" "$BASE$H/measurements")" = 401 ] || fail "no token accepted"
[ "$(code -X POST -H 'Authorization: Bearer wrong' -H 'Content-Type: application/json' -d "$body" "$BASE$H/measurements")" = 401 ] || fail "wrong token accepted"
[ "$(code -X PUT -H "Authorization: Bearer ${HEATMPC_TOKEN}x" -H 'Content-Type: application/json' -d '{"rooms":{"0.1":25}}' "$BASE$H/references")" = 401 ] || fail "longer token accepted"
[ "$(api GET "$H/references" | jq '.rooms["0.1"]')" = 21 ] || fail "refused write changed references"
[ "$(code "$BASE$H/setpoints")" = 200 ] || fail "open read refused"
api POST "$H/measurements" "$body" >/dev/null; expect_status 200 "write with the token"
stop_server
echo "read-secret" > "$WORK/read-token"
start_server --read-token-file "$WORK/read-token"
[ "$(code "$BASE$H/setpoints")" = 401 ] || fail "read without read token"
[ "$(code -H 'Authorization: Bearer read-secret' "$BASE$H/setpoints")" = 200 ] || fail "read token refused"
[ "$(code -H 'Authorization: Bearer read-secret' -X POST -H 'Content-Type: application/json' -d "$body" "$BASE$H/measurements")" = 401 ] || fail "read token wrote (or was not told it is read-only)"
[ "$(code "$BASE/api/v1/health")" = 200 ] || fail "health must stay open"
# The dashboard's page and files load without a token (the page asks for it for reads).
[ "$(code "$BASE/")" = 200 ] || fail "the dashboard page needs a token"
[ "$(code "$BASE/static/app.js")" = 200 ] || fail "the dashboard's script needs a token"
[ "$(code "$BASE/vendor/uplot/uPlot.iife.min.js")" = 200 ] || fail "uPlot needs a token"
[ "$(code "$BASE/api/v1/houses")" = 401 ] || fail "house data without the read token"
stop_server
if "$HEATMPC" serve --listen 0.0.0.0:0 --data-dir "$WORK/data" >"$WORK/remote.log" 2>&1; then fail "non-loopback without --allow-remote started"; fi
grep -q "allow-remote" "$WORK/remote.log" || fail "no explanation for refusing 0.0.0.0"
echo "service_auth: ok"
