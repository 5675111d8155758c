#!/usr/bin/env python3
"""Markdown tables of `heatmpc simulate --json` runs of the actuation profiles
(docs/installation-profiles.md): the totals, then cold / warm K h per room.

usage: scripts/profile_tables.py [--rows] NAME=FILE.json ... (the first is the baseline)
--rows: one row per run instead (cost against the first, cold and warm K h, the coldest
room), for runs over several seeds or upper layers."""
import json
import sys


def rows(runs):
    base = runs[0][1]["cost_dkk"]
    print("| run | cost (DKK) | x %s | cold / warm (K h) | coldest room (cold K h) |" % runs[0][0])
    print("|---|---|---|---|---|")
    for name, k in runs:
        room, worst = max(k["rooms"].items(), key=lambda kv: kv[1]["discomfort_cold_kh"])
        print("| %s | %.2f | %.3f | %.2f / %.2f | %s (%.2f) |" % (
            name, k["cost_dkk"], k["cost_dkk"] / base, k["discomfort_cold_kh"],
            k["discomfort_warm_kh"], room, worst["discomfort_cold_kh"]))


def main(args):
    as_rows = bool(args) and args[0] == "--rows"
    if as_rows:
        args = args[1:]
    if not args or any("=" not in a for a in args):
        sys.exit(__doc__)
    runs = []
    for arg in args:
        name, path = arg.split("=", 1)
        with open(path) as f:
            runs.append((name, json.load(f)["mpc"]))
    if as_rows:
        rows(runs)
        return
    base = runs[0][1]["cost_dkk"]
    print("| profile | cost (DKK) | vs %s | electricity (kWh) | heat (kWh) | cold / warm (K h) "
          "| compressor starts | low-load stops |" % runs[0][0])
    print("|---|---|---|---|---|---|---|---|")
    for name, k in runs:
        print("| `%s` | %.2f | %+.1f %% | %.1f | %.1f | %.2f / %.2f | %d | %d |" % (
            name, k["cost_dkk"], 100.0 * (k["cost_dkk"] / base - 1.0), k["energy_kwh"],
            k["heat_kwh"], k["discomfort_cold_kh"], k["discomfort_warm_kh"],
            k["compressor_starts"], k["low_load_stops"]))
    print()
    print("| room | " + " | ".join("`%s`" % name for name, _ in runs) + " |")
    print("|---|" + "---|" * len(runs))
    for room in runs[0][1]["rooms"]:
        cells = ["%.2f / %.2f" % (k["rooms"][room]["discomfort_cold_kh"],
                                  k["rooms"][room]["discomfort_warm_kh"]) for _, k in runs]
        print("| %s | %s |" % (room, " | ".join(cells)))


if __name__ == "__main__":
    main(sys.argv[1:])
