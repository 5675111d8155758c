#!/usr/bin/env bash
# heatmpc simulate end to end: a 2-day baseline run writes KPIs, CSV and charts; the MPC
# controller, not registered in this build, is refused plainly.
set -euo pipefail
bin=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin" simulate --controller rbc --days 2 --scenario synthetic --json "$out/k.json" \
  --csv "$out/s.csv" > "$out/stdout" 2> "$out/stderr"
for key in discomfort_kh_per_zone discomfort_kh_worst_zone comfort_rms_mean_k cost_dkk \
           electric_kwh grid_kwh heat_kwh hp_starts fallback_steps step_ms_median \
           step_ms_p99 wall_s; do
  jq -e ".rbc | has(\"$key\")" "$out/k.json" > /dev/null || { echo "missing $key"; exit 1; }
done
jq -e '.rbc.heat_kwh > 10 and .rbc.fallback_steps == 0 and (.rbc.discomfort_kh_per_zone | length) == 11' \
  "$out/k.json" > /dev/null || { echo "implausible KPIs"; cat "$out/k.json"; exit 1; }
rows=$(wc -l < "$out/s.csv")
[ "$rows" -eq $((2 * 96 + 1)) ] || { echo "expected 193 CSV lines, got $rows"; exit 1; }
if command -v gnuplot > /dev/null; then
  "$bin" simulate --days 1 --plot "$out/plots" > /dev/null 2>&1
  for chart in rooms supply valves heat price-grid; do
    [ -s "$out/plots/rbc-$chart.png" ] || { echo "chart $chart missing"; exit 1; }
  done
fi
if "$bin" simulate --controller mpc --days 1 > "$out/mpc.out" 2> "$out/mpc.err"; then
  echo "mpc should not run in this build"; exit 1
fi
grep -q "not in this build" "$out/mpc.err" || { cat "$out/mpc.err"; exit 1; }
if "$bin" simulate --compare --days 1 > /dev/null 2> "$out/cmp.err"; then exit 1; fi
grep -q "not in this build" "$out/cmp.err"
echo "simulate integration: ok"
