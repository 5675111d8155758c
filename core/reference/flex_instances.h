#pragma once
// Seeded random flex MPC instances in the ranges the thesis's January test sees: ambient
// -8..8 C with a daily swing, sun by day, prices 0.5..4 DKK/kWh with an evening peak, PV by
// day, state within +-1.5 K of the reference and a random on/off history. Shared by the
// tests and `heatmpc bench flex`, so both measure the same kind of problem; a template so
// each keeps its generator (and so its instances).

#include <algorithm>
#include <cmath>
#include <random>

#include "core/common/units.h"
#include "core/control/flex_mpc_types.h"

namespace heatmpc {

template <typename Rng>
FlexMpcInput RandomFlexInstance(int horizon, Rng& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  FlexMpcInput in;
  const double mean_c = -8.0 + 16.0 * uni(rng), swing = 1.0 + 4.0 * uni(rng);
  const int start_hour = static_cast<int>(24 * uni(rng));
  const double reference_c = 20.0 + 2.0 * uni(rng);
  const double sun = uni(rng), pv_peak_w = 1500.0 * uni(rng), base = 0.5 + 1.5 * uni(rng);
  for (int j = 0; j < horizon; ++j) {
    const double hour = std::fmod(start_hour + j, 24.0);
    const double daylight = std::max(0.0, std::sin(M_PI * (hour - 7.0) / 10.0));
    in.ambient_temperature_k.push_back(
        KelvinFromCelsius(mean_c + swing * std::sin(M_PI * (hour - 9.0) / 12.0)));
    in.solar_intensity.push_back(0.4 * sun * daylight);
    in.price_dkk_per_kwh.push_back(base * (0.6 + 0.8 * uni(rng)) +
                                   (hour >= 17 && hour < 20 ? 1.5 : 0.0));
    in.pv_power_w.push_back(pv_peak_w * daylight * (0.5 + 0.5 * uni(rng)));
    in.reference_k.push_back(KelvinFromCelsius(reference_c));
  }
  in.state_k = {KelvinFromCelsius(reference_c + 3.0 * uni(rng) - 1.0),
                KelvinFromCelsius(reference_c + 3.0 * uni(rng) - 1.5)};
  in.supply_temperature_k = KelvinFromCelsius(25.0 + 10.0 * uni(rng));
  const int history = static_cast<int>(4 * uni(rng));
  for (int i = 0; i < history; ++i) in.heat_pump_on_history.push_back(uni(rng) < 0.5);
  return in;
}

}  // namespace heatmpc
