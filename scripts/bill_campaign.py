#!/usr/bin/env python3
"""The bill of a `heatmpc simulate --campaign --json FILE` campaign run on a house file with
tariffs and an export rule (docs/prices.md): per run the thermostat's and the MPC's import
cost, export income and net (import - export income), and the MPC's net against the
thermostat's.

usage: scripts/bill_campaign.py CAMPAIGN.json"""
import json
import sys


def main(args):
    if len(args) != 1:
        sys.exit(__doc__)
    with open(args[0]) as f:
        campaign = json.load(f)
    print("| family | period | seed | thermostat import / export / net DKK | MPC import / export / net DKK | MPC net x thermostat |")
    print("|---|---|---|---|---|---|")
    totals = [0.0, 0.0]
    for run in campaign["runs"]:
        nets = []
        cells = []
        for name in ("rbc", "mpc"):
            k = run[name]
            income = k.get("export_income_dkk") or 0.0
            nets.append(k["cost_dkk"] - income)
            cells.append("%.2f / %.2f / %.2f" % (k["cost_dkk"], income, nets[-1]))
        totals[0] += nets[0]
        totals[1] += nets[1]
        print("| %s | %s | %d | %s | %s | %.3f |" % (run["family"], run["scenario"], run["seed"],
                                                     cells[0], cells[1], nets[1] / nets[0]))
    print("\nnet over all runs: MPC %.2f DKK, thermostat %.2f DKK: %.3f x" % (
        totals[1], totals[0], totals[1] / totals[0]))


if __name__ == "__main__":
    main(sys.argv[1:])
