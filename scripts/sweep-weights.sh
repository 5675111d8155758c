#!/usr/bin/env bash
# Closed-loop sweep of the two weights that decide the MPC's trade-off between cost and
# comfort (docs/closed-loop.md): the flex MPC's tracking weight (DKK per K^2 per hour) and
# the comfort MPC's P_h weight factor. Each run is the whole scenario, MPC only; the
# baseline's figures come from `heatmpc simulate --controller rbc --scenario S`.
# Usage: bash scripts/sweep-weights.sh [scenario] [build/bin/heatmpc]
set -euo pipefail
cd "$(dirname "$0")/.."
scenario=${1:-thesis}
bin=${2:-build/bin/heatmpc}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%-8s %-8s %9s %11s %9s %9s\n' flex_w heat_x cost_dkk discomf_kh cold_kh rms_k
for point in "0.5 50" "0.7 50" "1.0 50" "1.0 200" "1.5 200"; do
  read -r w x <<<"$point"
  jq ".flex_mpc.tracking_weight_dkk_per_k2 = $w | .comfort_mpc.heat_weight_factor = $x" \
    houses/bk2020.json > "$work/house.json"
  "$bin" simulate --controller mpc --scenario "$scenario" --house "$work/house.json" \
    --json "$work/k.json" > /dev/null
  jq -r --arg w "$w" --arg x "$x" '.mpc | [$w, $x, .cost_dkk, .discomfort_kh_total,
      .discomfort_cold_kh_total, .comfort_rms_mean_k] | @tsv' "$work/k.json" |
    awk '{printf "%-8s %-8s %9.2f %11.2f %9.2f %9.4f\n", $1, $2, $3, $4, $5, $6}'
done
