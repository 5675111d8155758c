#pragma once
// Scenario builders for the flex MPC tests: winter days with price curves, PV and history.

#include <cmath>
#include <random>
#include <vector>

#include "core/common/units.h"
#include "core/control/flex_mpc_types.h"
#include "core/house/house.h"
#include "core/reference/flex_instances.h"

namespace heatmpc::testing {

// A day at a constant ambient temperature, no sun, flat price, reference 21 C, house at
// the reference in steady state is not assumed: floor and room start at start_c.
inline FlexMpcInput FlatDay(int horizon, double ambient_c, double price_dkk_per_kwh,
                            double start_c = 21.0) {
  FlexMpcInput in;
  in.state_k = {KelvinFromCelsius(start_c + 1.0), KelvinFromCelsius(start_c)};
  in.ambient_temperature_k.assign(horizon, KelvinFromCelsius(ambient_c));
  in.solar_intensity.assign(horizon, 0.0);
  in.price_dkk_per_kwh.assign(horizon, price_dkk_per_kwh);
  in.pv_power_w.assign(horizon, 0.0);
  in.reference_k.assign(horizon, KelvinFromCelsius(21.0));
  in.supply_temperature_k = KelvinFromCelsius(30.0);
  return in;
}

// Seeded random instance (core/control/flex_instances.h).
inline FlexMpcInput RandomInstance(int horizon, unsigned seed) {
  std::mt19937 rng(seed);
  return RandomFlexInstance(horizon, rng);
}

inline HouseConfig WithHorizon(const HouseConfig& house, int horizon) {
  HouseConfig h = house;
  h.flex_mpc.horizon_steps = horizon;
  return h;
}

}  // namespace heatmpc::testing
