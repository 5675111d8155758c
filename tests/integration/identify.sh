#!/usr/bin/env bash
# heatmpc identify end to end (docs/identification.md): fits history generated on the twin
# and history read from a `simulate --csv` file, writes a house file that loads and a
# report with per-room RMS; bad input is an error that says why.
set -euo pipefail
bin=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

"$bin" identify --simulate-seed 2 --days 4 --holdout-days 2 --sensor-noise --json "$out/r.json" \
  --out-house "$out/house.json" 2> "$out/err" || { cat "$out/err"; exit 1; }
jq -e '(.accepted | type) == "boolean" and (.reason | length) > 0 and (.rooms | length) == 11
       and ([.rooms[] | .old_rms_k["24h"], .new_rms_k["24h"], .physical_rms_k["24h"]]
            | all(. > 0))
       and (.parameters | length) > 60 and .parameters[0].path == "/rooms/0/floor_capacity_j_per_k"
       and .fit.wall_s > 0 and .holdout_samples == 192 and (.source | endswith("noise and bias"))
       and .heat.samples > 0 and .heat.rms_new_w > 0' "$out/r.json" > /dev/null ||
  { echo "implausible report"; head -c 2000 "$out/r.json"; exit 1; }
"$bin" bench ekf --house "$out/house.json" --steps 10 > /dev/null 2> "$out/ekf.err" ||
  { echo "fitted house does not load"; cat "$out/ekf.err"; exit 1; }

"$bin" simulate --controller rbc --days 5 --seed 3 --csv "$out/s.csv" > /dev/null 2>&1
"$bin" identify --csv "$out/s.csv" --holdout-days 2 --json "$out/c.json" 2> "$out/err" ||
  { cat "$out/err"; exit 1; }
jq -e '(.rooms | length) == 11 and (.source | startswith("csv: ")) and (has("physical_total_rms_k") | not)' \
  "$out/c.json" > /dev/null || { echo "implausible CSV report"; head -c 2000 "$out/c.json"; exit 1; }

"$bin" simulate --controller rbc --days 2 --csv "$out/short.csv" > /dev/null 2>&1
if "$bin" identify --csv "$out/short.csv" > /dev/null 2> "$out/bad.err"; then exit 1; fi
grep -q "too few samples" "$out/bad.err" || { cat "$out/bad.err"; exit 1; }
set +e
"$bin" identify --csv "$out/s.csv" --simulate-seed 1 > /dev/null 2> "$out/both.err"
[ $? -eq 2 ] || { echo "both sources should be a usage error"; exit 1; }
set -e
grep -q "exactly one of" "$out/both.err" || { cat "$out/both.err"; exit 1; }
"$bin" bench identify --days 2 --repeats 1 --json > "$out/bench.json" 2> /dev/null
jq -e '.rooms == 11 and .fit_samples == 192 and .wall_s_median > 0 and .simulations > 0' \
  "$out/bench.json" > /dev/null || { echo "bench identify"; cat "$out/bench.json"; exit 1; }
echo "identify integration: ok"
