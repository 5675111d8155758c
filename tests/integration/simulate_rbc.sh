#!/usr/bin/env bash
# heatmpc simulate end to end: a 2-day baseline run writes KPIs, CSV and charts; --compare
# runs both controllers on the same plant and writes both sets of KPIs.
set -euo pipefail
bin=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin" simulate --controller rbc --days 2 --scenario synthetic --json "$out/k.json" \
  --csv "$out/s.csv" > "$out/stdout" 2> "$out/stderr"
for key in rooms discomfort_kh discomfort_kh_worst_room worst_room comfort_rms_mean_k cost_dkk \
           energy_kwh grid_energy_kwh heat_kwh compressor_starts fallback_steps step_ms_median \
           step_ms_p99 wall_s; do
  jq -e ".rbc | has(\"$key\")" "$out/k.json" > /dev/null || { echo "missing $key"; exit 1; }
done
jq -e '.rbc.heat_kwh > 10 and .rbc.fallback_steps == 0 and (.rbc.rooms | length) == 11' \
  "$out/k.json" > /dev/null || { echo "implausible KPIs"; cat "$out/k.json"; exit 1; }
rows=$(wc -l < "$out/s.csv")
[ "$rows" -eq $((2 * 96 + 1)) ] || { echo "expected 193 CSV lines, got $rows"; exit 1; }
# scripts/install-deps.sh installs gnuplot-nox: without it the chart checks would not run.
command -v gnuplot > /dev/null || { echo "gnuplot is missing (scripts/install-deps.sh installs it)"; exit 1; }
"$bin" simulate --days 1 --plot "$out/plots" > /dev/null 2>&1
for chart in rooms supply valves heat price-grid; do
  [ -s "$out/plots/rbc-$chart.png" ] || { echo "chart $chart missing"; exit 1; }
done
"$bin" simulate --compare --days 1 --scenario synthetic --json "$out/cmp.json" \
  > /dev/null 2> "$out/cmp.err" || { cat "$out/cmp.err"; exit 1; }
jq -e '(.rbc | has("cost_dkk")) and (.mpc | has("cost_dkk")) and .mpc.heat_kwh > 1' \
  "$out/cmp.json" > /dev/null || { echo "compare KPIs missing"; cat "$out/cmp.json"; exit 1; }
if "$bin" simulate --controller nonsense --days 1 > /dev/null 2> "$out/bad.err"; then exit 1; fi
grep -q "unknown controller" "$out/bad.err" || { cat "$out/bad.err"; exit 1; }
echo "simulate integration: ok"
