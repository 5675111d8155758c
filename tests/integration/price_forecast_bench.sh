#!/usr/bin/env bash
# `heatmpc bench price-forecast` on the repository's real DK1/DK2 prices (docs/prices.md):
# on the held-out months (2024, nothing fitted on them), over all of them together, the
# forecaster's mean absolute error at 24-36 h and 36-48 h past the last published hour is
# below both naive methods' in both areas; the PriceForecasterOptions defaults are still
# the weights the bench fits on the training months; the table prints the data's limits.
# It does not claim every single month: in January 2024 the forecaster loses to
# same-hour-yesterday at 24-48 h in both areas (DK1 at 24-36 h by 0.0003 DKK/kWh), and the
# table says so (docs/prices.md).
set -euo pipefail
HEATMPC=${1:?usage: $0 path/to/heatmpc}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/heatmpc-price-forecast.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$HEATMPC" bench price-forecast --json >"$WORK/out.json"
jq -e '.default_weights_match_fit == true' "$WORK/out.json" >/dev/null ||
  fail "the fitted weights differ from the PriceForecasterOptions defaults: $(jq -c .weights "$WORK/out.json")"
jq -e '.heldout_months.DK1 | length == 5' "$WORK/out.json" >/dev/null || fail "DK1 held-out months"
jq -e '.train_months.DK2 | length == 9' "$WORK/out.json" >/dev/null || fail "DK2 train months"
for area in DK1 DK2; do
  for band in 24 36; do
    row=$(jq -c --arg a "$area" --argjson b "$band" \
      '.results[] | select(.split == "heldout" and .area == $a and .month == "all" and .band_h[0] == $b)' \
      "$WORK/out.json")
    [ -n "$row" ] || fail "no held-out row for $area at $band h"
    echo "$row" | jq -e '.issues > 100 and
      .mae_dkk_per_kwh.forecaster < .mae_dkk_per_kwh.same_hour_yesterday and
      .mae_dkk_per_kwh.forecaster < .mae_dkk_per_kwh.same_hour_last_week' >/dev/null ||
      fail "$area $band-$((band + 12)) h: the forecaster does not beat both naive methods: $row"
  done
done
"$HEATMPC" bench price-forecast >"$WORK/table.txt"
grep -q "^Data limits: Issue 29 asks for at least two years" "$WORK/table.txt" || fail "no data limits"
grep -q "^DK2 train months:    2020-10" "$WORK/table.txt" || fail "no train months in the table"
echo "price_forecast_bench: ok"
