#!/usr/bin/env python3
"""How well a controller met a reference schedule, from `heatmpc simulate --csv` files.

Splits the KPI's discomfort (band +-1 K around the reference in force, K h summed over
rooms) by what the occupants asked for at that time: cold while the comfort reference
(the higher one) is in force is what people feel; warm while the setback is in force is
heat the setback was meant to save. Also the area-weighted mean room temperature at the
start of each comfort period (did the house get there in time?).

usage: scripts/schedule_comfort.py FILE.csv [FILE.csv ...]   (prints one JSON per file)
"""
import csv
import json
import sys


def analyse(path, band_k=1.0, period_h=0.25):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    rooms = [k[len("room_"):-2] for k in rows[0] if k.startswith("room_")]
    high = max(float(r["mean_reference_c"]) for r in rows)
    out = {"file": path, "comfort_reference_c": high, "cold_kh_in_comfort": 0.0,
           "warm_kh_in_comfort": 0.0, "cold_kh_in_setback": 0.0, "warm_kh_in_setback": 0.0,
           "comfort_hours": 0.0}
    starts = []
    previous_ref = None
    for r in rows:
        ref = float(r["mean_reference_c"])
        comfort = ref >= high - 1e-6
        if comfort:
            out["comfort_hours"] += period_h
        for room in rooms:
            t, rr = float(r["room_" + room + "_c"]), float(r["reference_" + room + "_c"])
            cold, warm = max(0.0, rr - band_k - t), max(0.0, t - rr - band_k)
            key = "in_comfort" if comfort else "in_setback"
            out["cold_kh_" + key] += cold * period_h
            out["warm_kh_" + key] += warm * period_h
        # The row's temperatures are at its end; the first row of a comfort period ends a
        # quarter-hour in, so the row before it holds the temperature at the switch.
        if comfort and previous_ref is not None and previous_ref < high - 1e-6:
            starts.append(previous_row_mean)
        previous_ref, previous_row_mean = ref, float(r["mean_room_c"])
    out["comfort_periods"] = len(starts)
    out["mean_room_c_at_comfort_start"] = sum(starts) / len(starts) if starts else None
    out["min_mean_room_c_at_comfort_start"] = min(starts) if starts else None
    for k, v in list(out.items()):
        if isinstance(v, float):
            out[k] = round(v, 3)
    return out


if __name__ == "__main__":
    for p in sys.argv[1:]:
        print(json.dumps(analyse(p)))
