#pragma once
// Scenario builders for the flex MPC tests: winter days with price curves, PV and history,
// and the solve and read-out helpers they share.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/common/units.h"
#include "core/control/flex_mpc.h"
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

// Optimality must not depend on how fast or loaded the machine is: a 10-minute budget
// (the budget's own behaviour is tested with an explicit tiny one).
inline FlexMpcResult MustSolve(const HouseConfig& house, const FlexMpcInput& in) {
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  EXPECT_TRUE(mpc.ok()) << mpc.status().message();
  StatusOr<FlexMpcResult> r = mpc->Solve(in, {.time_budget_ms = 600000.0});
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? *r : FlexMpcResult{};
}

// The plan's on/off schedule (1 on, 0 off).
inline std::vector<int8_t> ScheduleOf(const FlexMpcResult& r) {
  std::vector<int8_t> s;
  for (const FlexHourPlan& h : r.hours) s.push_back(h.heat_pump_on ? 1 : 0);
  return s;
}

// Planned heat over hours [from, to), kWh.
inline double HeatKwh(const FlexMpcResult& r, int from, int to) {
  double sum = 0.0;
  for (int j = from; j < to; ++j) sum += r.hours[j].heat_power_w / 1000.0;
  return sum;
}

}  // namespace heatmpc::testing
