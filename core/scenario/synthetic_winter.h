#pragma once
// A generated Danish winter: deterministic scenario data so that a fresh clone can run
// closed-loop simulations without any data files. It is SYNTHETIC: statistically shaped
// like a Copenhagen January (mean about 1 C, day-to-day swings of a few kelvin, low sun,
// mostly overcast, DK2-like spot prices), not a record of any real period.
//
// - Outdoor temperature: daily means from an AR(1) process (mean_temperature_c,
//   day_to_day_std_k, lag-one correlation 0.75) linearly joined at noon, a diurnal cosine
//   (minimum near 07 UTC, maximum near 13 UTC) whose amplitude grows on clear days, and a
//   small hourly AR(1) noise.
// - Irradiance: clear-sky GHI from solar geometry at latitude_deg/longitude_deg
//   (declination, hour angle, Haurwitz clear-sky model GHI = 1098 cos z exp(-0.057/cos z))
//   times the Kasten-Czeplak cloud factor (1 - 0.75 c^3.4), with a daily cloudiness c in
//   [0,1] (AR(1), mostly overcast) and hourly cloud noise.
// - Prices: a daily level (log-normal AR(1) around mean_price_dkk_per_kwh) times an hourly
//   profile in Danish local time with morning (07-09) and evening (17-20) peaks and a
//   night trough, lower at weekends, with hourly noise. Spot price only (no tariffs/taxes).
// PV is left to the plant (pv_area_m2 * pv_efficiency * GHI from the house file).
//
// Thread-safety: pure function of its options.

#include <cstdint>

#include "core/scenario/scenario.h"

namespace heatmpc {

struct SyntheticWinterOptions {
  uint64_t seed = 1;                     // same seed, same winter
  int64_t start_time_s = 1609459200;     // 2021-01-01T00:00:00Z
  int days = 28;                         // simulated days
  int extra_days = 3;                    // data past the end so forecasts can look ahead
  double latitude_deg = 55.7;            // Copenhagen area
  double longitude_deg = 12.5;           // east
  double mean_temperature_c = 1.0;       // January mean in eastern Denmark is about 1 C
  double day_to_day_std_k = 3.0;         // stationary std of the daily mean
  double mean_cloudiness = 0.7;          // 0 clear .. 1 overcast
  double mean_price_dkk_per_kwh = 0.38;  // DK2 January 2021: 378 DKK/MWh
};

// Weather and prices only; the caller sets name, references and the simulated period.
Scenario GenerateSyntheticWinter(const SyntheticWinterOptions& options);

// Cosine of the solar zenith angle at a time and place (negative below the horizon).
double SolarZenithCosine(int64_t time_s, double latitude_deg, double longitude_deg);

}  // namespace heatmpc
