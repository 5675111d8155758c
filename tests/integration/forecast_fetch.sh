#!/usr/bin/env bash
# The forecast fetchers against a local HTTP server serving Energi Data Service's and
# Open-Meteo's response formats (tests/fixtures/forecasts/, no internet): off by default;
# enabled by API, quarter-hour day-ahead prices stored at their resolution with the house's
# tariffs (the bill's price), weather with the radiation hour shifted; failures (HTTP 500,
# HTTP 400 with the service's error body, malformed JSON) keep the stored forecast, are
# retried with backoff and reported in GET .../forecast-sources, health and metrics; an
# uploaded price is taken as given; settings survive a restart; a house file can enable
# fetching by itself.
source "$(dirname "$0")/common.bash"
HERE=$(cd "$(dirname "$0")" && pwd)
FIXTURES="$HERE/../fixtures/forecasts"
node "$HERE/fixture_server.mjs" "$FIXTURES" "$WORK/requests.log" > "$WORK/fixture.out" 2>&1 &
FIXTURE_PID=$!
fixture_cleanup() { kill "$FIXTURE_PID" 2>/dev/null || true; cleanup; }
trap fixture_cleanup EXIT
for _ in $(seq 1 100); do grep -q listening "$WORK/fixture.out" && break; sleep 0.1; done
FIXTURE=http://127.0.0.1:$(awk '/listening/ {print $2}' "$WORK/fixture.out")
mode() { curl -s "$FIXTURE/_mode?$1" >/dev/null; }
touch "$WORK/requests.log"

start_server --energi-data-service-url "$FIXTURE" --open-meteo-url "$FIXTURE" --fetch-retry-s 1
S=$H/forecast-sources
sleep 1.5
[ ! -s "$WORK/requests.log" ] || fail "fetched without being enabled: $(cat "$WORK/requests.log")"
api GET "$S" | jq -e '.origin == "house_file" and .settings.prices.enabled == false and .status.prices == null' >/dev/null ||
  fail "defaults: $(cat "$WORK/body")"

# Bad settings are 422 with the field, and change nothing.
api PUT "$S" '{"prices":{"enabled":true,"area":"SE3"}}' >/dev/null
expect_status 422 "area SE3"
jq -e '.error.field == "/prices/area"' "$WORK/body" >/dev/null || fail "field: $(cat "$WORK/body")"
api PUT "$S" '{"tariffs":{"network_tariff_dkk_per_kwh":[0.1]}}' >/dev/null
expect_status 422 "tariff of one hour"
api GET "$S" | jq -e '.origin == "house_file"' >/dev/null || fail "a refused PUT changed the settings"

tariffs=$(jq -nc '[range(24)] | map(if . >= 17 and . < 21 then 0.40 else 0.10 end)')
settings=$(jq -nc --argjson t "$tariffs" '{prices: {enabled: true, area: "DK1"},
  weather: {enabled: true, latitude_deg: 55.78, longitude_deg: 12.52},
  tariffs: {network_tariff_dkk_per_kwh: $t, other_dkk_per_kwh: 0.8, vat_factor: 1.25}}')
api PUT "$S" "$settings" >/dev/null
expect_status 200 "PUT forecast-sources"
wait_fetch() { # wait_fetch KIND JQ_FILTER
  for _ in $(seq 1 100); do
    api GET "$S" | jq -e ".status.$1 != null and (.status.$1 | $2)" >/dev/null && return 0
    sleep 0.1
  done
  fail "$1 fetch never satisfied $2: $(cat "$WORK/body")"
}
wait_fetch prices '.ok and .points_stored == 192 and .resolution_s == 900'
wait_fetch weather '.ok and .points_stored == 94 and .resolution_s == 3600'
grep -Eq 'GET /dataset/DayAheadPrices\?start=.*timezone=UTC.*filter=%7B%22PriceArea%22(:|%3A)%5B%22DK1%22%5D%7D' "$WORK/requests.log" ||
  fail "price request: $(cat "$WORK/requests.log")"
grep -Eq 'GET /v1/forecast\?latitude=55.7800&longitude=12.5200&hourly=temperature_2m(,|%2C)shortwave_radiation' "$WORK/requests.log" ||
  fail "weather request: $(cat "$WORK/requests.log")"

# Quarter-hour prices stored and read back at their resolution, as the bill's price.
prices=$(api GET "$H/forecasts/prices?from=2025-10-01T00:00:00Z&to=2025-10-03T00:00:00Z")
[ "$(jq '.points | length' <<<"$prices")" = 192 ] || fail "192 quarter-hour points expected"
jq -e '[.points[0:2][].time] == ["2025-10-01T00:00:00Z", "2025-10-01T00:15:00Z"]' <<<"$prices" >/dev/null ||
  fail "quarter hours: $(jq -c '.points[0:2]' <<<"$prices")"
spot() { jq --arg t "$1" '.records[] | select(.TimeUTC == $t) | .DayAheadPriceDKK / 1000' "$FIXTURES/eds_dayaheadprices_dk1_2025-10-01.json"; }
stored() { jq --arg t "$1" '.points[] | select(.time == $t) | .price_dkk_per_kwh' <<<"$prices"; }
# 17:00 Danish summer time = 15:00 UTC: the peak tariff; 14:45 UTC the day tariff.
for case in "2025-10-01T15:00:00 0.40" "2025-10-01T14:45:00 0.10" "2025-10-02T03:30:00 0.10"; do
  read -r t tariff <<<"$case"
  want=$(awk -v s="$(spot "$t")" -v n="$tariff" 'BEGIN { printf "%.6f", (s + n + 0.8) * 1.25 }')
  got=$(awk -v g="$(stored "${t}Z")" 'BEGIN { printf "%.6f", g }')
  [ "$want" = "$got" ] || fail "price at $t: stored $got, bill price $want"
done
weather=$(api GET "$H/forecasts/weather?from=2025-09-30T00:00:00Z&to=2025-10-04T00:00:00Z")
[ "$(jq '.points | length' <<<"$weather")" = 94 ] || fail "94 weather points expected"
# Open-Meteo's radiation at 12:00 is the mean of 11-12: stored at 11:00.
want=$(jq '.hourly.shortwave_radiation[12]' "$FIXTURES/open_meteo_forecast_lyngby_2025-09-30.json")
got=$(jq '.points[] | select(.time == "2025-09-30T11:00:00Z") | .solar_irradiance_w_m2' <<<"$weather")
[ "$want" = "$got" ] || fail "irradiance at 11:00: $got, expected $want"

# Failures keep what is stored, are retried with backoff and reported.
before=$(api GET "$H/forecasts/prices?from=2025-10-01T00:00:00Z&to=2025-10-03T00:00:00Z" | jq -c .points)
for m in http500 http400 malformed; do
  mode "prices=$m"
  api PUT "$S" "$settings" >/dev/null  # new settings: fetched at once
  case $m in
    http500) why='HTTP 500' ;;
    http400) why='HTTP 400' ;;
    malformed) why='no JSON' ;;
  esac
  wait_fetch prices ".ok == false and (.last_error | contains(\"$why\"))"
  after=$(api GET "$H/forecasts/prices?from=2025-10-01T00:00:00Z&to=2025-10-03T00:00:00Z" | jq -c .points)
  [ "$before" = "$after" ] || fail "a failed fetch ($m) changed the stored prices"
done
wait_fetch prices '.consecutive_failures >= 2'  # retried (1 s, then 2 s) without a new PUT
api GET /api/v1/health | jq -e '.status == "ok" and .automation.forecast_fetch.failing == 1 and .automation.forecast_fetch.failing_sources == ["default/prices"]' >/dev/null ||
  fail "health: $(cat "$WORK/body")"
curl -s "$BASE/metrics" > "$WORK/metrics"
grep -q '^heatmpc_forecast_fetch_failing{house="default",kind="prices"} 1' "$WORK/metrics" || fail "metrics: failing"
grep -q 'heatmpc_forecast_fetch_total{house="default",kind="prices",outcome="failure"}' "$WORK/metrics" || fail "metrics: total"
mode "prices=ok"
wait_fetch prices '.ok and .consecutive_failures == 0'
api GET /api/v1/health | jq -e '.automation.forecast_fetch.failing == 0' >/dev/null || fail "still failing"

# An uploaded price is taken as given (no tariffs), at any resolution.
api PUT "$H/forecasts/prices" '{"points":[{"time":"2025-10-05T00:00:00Z","price_dkk_per_kwh":0.5},{"time":"2025-10-05T00:15:00Z","price_dkk_per_kwh":0.75},{"time":"2025-10-05T00:20:00Z","price_dkk_per_kwh":0.25}]}' >/dev/null
expect_status 200 "uploaded quarter-hour prices"
[ "$(api GET "$H/forecasts/prices?from=2025-10-05T00:00:00Z&to=2025-10-06T00:00:00Z" | jq -c '[.points[] | [.time, .price_dkk_per_kwh]]')" = \
  '[["2025-10-05T00:00:00Z",0.5],["2025-10-05T00:15:00Z",0.75],["2025-10-05T00:20:00Z",0.25]]' ] ||
  fail "uploaded prices: $(cat "$WORK/body")"

# The API's settings survive a restart; a house file enables fetching by itself.
jq --argjson s "$settings" '.id = "fetched" | .forecast_sources = ($s | .prices.area = "DK1")' \
  "$HERE/../../houses/bk2020.json" > "$WORK/fetched.json"
stop_server
start_server --house "$WORK/fetched.json" --energi-data-service-url "$FIXTURE" --open-meteo-url "$FIXTURE"
api GET "$S" | jq -e '.origin == "api" and .settings.tariffs.vat_factor == 1.25' >/dev/null ||
  fail "settings lost on restart: $(cat "$WORK/body")"
for _ in $(seq 1 100); do
  api GET /api/v1/houses/fetched/forecast-sources | jq -e '.origin == "house_file" and .status.prices.ok' >/dev/null && break
  sleep 0.1
done
api GET /api/v1/houses/fetched/forecast-sources | jq -e '.status.prices.ok and .status.weather.ok' >/dev/null ||
  fail "house-file sources: $(cat "$WORK/body")"
echo "forecast_fetch: ok (192 quarter-hour prices with tariffs, 94 weather hours; HTTP 500, HTTP 400 and malformed answers kept the stored forecast and were reported)"
