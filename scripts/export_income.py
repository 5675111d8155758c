#!/usr/bin/env python3
"""Import cost, export income and their difference of `heatmpc simulate --csv` runs at one
house file's tariffs (docs/prices.md, "The bill's price"), so a run planned without export
prices can be priced as the bill would price it. The CSV's price column is the bill's
price (simulate adds the house file's tariffs to the spot prices); the spot price behind it
is recovered as the server does, and PV the heat pump leaves for the grid earns the house
file's export rule. From the 15-minute rows, so within about 1 % of the KPIs' 60 s figures.

usage: scripts/export_income.py HOUSE.json RUN.csv ..."""
import csv
import datetime
import json
import sys
import zoneinfo

COPENHAGEN = zoneinfo.ZoneInfo("Europe/Copenhagen")


def main(args):
    if len(args) < 2:
        sys.exit(__doc__)
    with open(args[0]) as f:
        tariffs = json.load(f)["forecast_sources"]["tariffs"]
    winter = tariffs.get("network_tariff_dkk_per_kwh") or [0.0] * 24
    summer = tariffs.get("network_tariff_summer_dkk_per_kwh") or winter
    vat, other = tariffs.get("vat_factor", 1.0), tariffs.get("other_dkk_per_kwh", 0.0)
    rule = tariffs.get("export_rule", "none")

    def export_price(spot):
        if rule == "spot_minus_fee":
            return spot - tariffs.get("export_fee_dkk_per_kwh", 0.0)
        if rule == "fixed":
            return tariffs.get("export_price_dkk_per_kwh", 0.0)
        return 0.0

    print("| run | import DKK | export kWh | export income DKK | import - export DKK |")
    print("|---|---|---|---|---|")
    for path in args[1:]:
        cost = income = exported = 0.0
        with open(path) as f:
            for row in csv.DictReader(f):
                t = datetime.datetime.fromisoformat(row["time"].replace("Z", "+00:00"))
                local = t.astimezone(COPENHAGEN)
                network = (summer if 4 <= local.month <= 9 else winter)[local.hour]
                bill = float(row["price_dkk_per_kwh"])
                spot = bill / vat - network - other
                electric, pv = float(row["electric_w"]), float(row["pv_w"])
                sent = max(0.0, pv - electric) / 1000.0 * 0.25
                cost += bill * max(0.0, electric - pv) / 1000.0 * 0.25
                income += export_price(spot) * sent
                exported += sent
        print("| %s | %.2f | %.1f | %.2f | %.2f |" % (path, cost, exported, income, cost - income))


if __name__ == "__main__":
    main(sys.argv[1:])
