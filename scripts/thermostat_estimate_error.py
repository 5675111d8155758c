#!/usr/bin/env python3
"""How far the thermostat estimate of GET .../kpis (docs/kpis.md, "The thermostat
estimate") is from the thermostat simulated on the same plant, per run of a
`heatmpc simulate --campaign --json FILE` campaign, and what that does to the savings a
homeowner reads (true: against the simulated thermostat; shown: against the estimate).

usage: scripts/thermostat_estimate_error.py CAMPAIGN.json"""
import json
import sys


def main(args):
    if len(args) != 1:
        sys.exit(__doc__)
    with open(args[0]) as f:
        campaign = json.load(f)
    print("| family | period | seed | thermostat DKK | estimate DKK | estimate / thermostat "
          "| MPC DKK | savings true | savings shown |")
    print("|---|---|---|---|---|---|---|---|---|")
    ratios, errors = [], []
    for run in campaign["runs"]:
        rbc, mpc = run["rbc"], run["mpc"]
        estimate = mpc["thermostat_estimate"]
        if estimate is None or not rbc["cost_dkk"]:
            continue
        ratio = estimate["cost_dkk"] / rbc["cost_dkk"]
        true_saving = 1.0 - mpc["cost_dkk"] / rbc["cost_dkk"]
        shown_saving = 1.0 - estimate["cost_same_hours_dkk"] / estimate["cost_dkk"]
        ratios.append(ratio)
        errors.append(shown_saving - true_saving)
        print("| %s | %s | %d | %.2f | %.2f | %.3f | %.2f | %.1f %% | %.1f %% |" % (
            run["family"], run["scenario"], run["seed"], rbc["cost_dkk"], estimate["cost_dkk"],
            ratio, mpc["cost_dkk"], 100 * true_saving, 100 * shown_saving))
    if ratios:
        print("\nestimate / thermostat: %.3f to %.3f, mean %.3f over %d runs; savings shown minus "
              "true: %+.1f to %+.1f points, mean %+.1f" % (
                  min(ratios), max(ratios), sum(ratios) / len(ratios), len(ratios),
                  100 * min(errors), 100 * max(errors), 100 * sum(errors) / len(errors)))


if __name__ == "__main__":
    main(sys.argv[1:])
