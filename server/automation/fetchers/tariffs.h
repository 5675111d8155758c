#pragma once
// The bill's price of a kWh from a day-ahead spot price and the house's tariffs
// (core/house/house.h, TariffConfig):
//   price = (spot + network_tariff_dkk_per_kwh[Danish local hour] + other_dkk_per_kwh)
//           * vat_factor
// Danish local time is CET (UTC+1) with summer time CEST (UTC+2) from the last Sunday of
// March 01:00 UTC to the last Sunday of October 01:00 UTC (the EU rule since 1996).
//
// Thread-safety: pure functions.

#include <cstdint>

#include "core/house/house.h"

namespace heatmpc::cli {

// Offset of Danish local time from UTC at utc_s, s (3600 or 7200).
int64_t DanishUtcOffsetS(int64_t utc_s);
// Hour of the Danish local day, 0-23.
int DanishLocalHour(int64_t utc_s);
// DKK/kWh as billed for energy bought in the period starting at time_s.
double BillPriceDkkPerKwh(double spot_dkk_per_kwh, int64_t time_s, const TariffConfig& tariffs);

}  // namespace heatmpc::cli
