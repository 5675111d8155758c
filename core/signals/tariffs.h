#pragma once
// The bill's price of a kWh bought from the grid and the price of a kWh of PV sent to it,
// from the day-ahead spot price and the house's tariffs (core/house/house.h, TariffConfig;
// docs/prices.md, "The bill's price"):
//   import = (spot + network[season][Danish local hour] + other) * vat_factor
//   export = spot - export_fee (spot_minus_fee), export_price (fixed), or 0 (none)
// The season is Tarifmodel 3.0's: the summer tariff (when given) from April to September
// by the Danish local month, the winter one from October to March. A stored price is the
// bill's import price; SpotFromBill inverts the rule above to recover the spot price for
// the export rule.
//
// Thread-safety: pure functions.

#include <cstdint>
#include <vector>

#include "core/house/house.h"

namespace heatmpc {

// The grid company's tariff in force at time_s, DKK/kWh (0 without one).
double NetworkTariffDkkPerKwh(int64_t time_s, const TariffConfig& tariffs);
// DKK/kWh as billed for energy bought in the period starting at time_s.
double BillPriceDkkPerKwh(double spot_dkk_per_kwh, int64_t time_s, const TariffConfig& tariffs);
// The spot price a bill's price was made from (the inverse of BillPriceDkkPerKwh).
double SpotFromBillDkkPerKwh(double bill_dkk_per_kwh, int64_t time_s, const TariffConfig& tariffs);
// DKK/kWh paid for PV sent to the grid in the period starting at time_s.
double ExportPriceDkkPerKwh(double spot_dkk_per_kwh, const TariffConfig& tariffs);
// The export price for a stored (bill's) price.
double ExportPriceForBillDkkPerKwh(double bill_dkk_per_kwh, int64_t time_s,
                                   const TariffConfig& tariffs);

// Danish local month, 1-12.
int DanishLocalMonth(int64_t utc_s);

}  // namespace heatmpc
