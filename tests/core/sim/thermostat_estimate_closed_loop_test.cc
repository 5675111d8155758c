// The thermostat estimate of the money figures (core/control/thermostat_estimate.h) against
// the thermostat simulated on plants that are not the house file: the savings a homeowner
// reads are only as honest as this estimate (docs/kpis.md, "The thermostat estimate").
#include <gtest/gtest.h>

#include "core/scenario/synthetic_winter.h"
#include "core/sim/closed_loop.h"
#include "core/sim/controller_factory.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

TEST(ThermostatEstimate, StaysWithinFifteenPercentOfTheSimulatedThermostatOnPlantsNotTheModel) {
  const HouseConfig& house = testing::DefaultHouse();
  SyntheticWinterOptions o;
  o.days = 7;
  Scenario s = GenerateSyntheticWinter(o);
  s.references = UniformReferences(static_cast<int>(house.rooms.size()), s.start_time_s, 21.0);
  for (uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE("plant seed " + std::to_string(seed));
    std::unique_ptr<Controller> rbc = MakeController("rbc", house).value();
    ClosedLoopOptions options;
    options.plant.seed = seed;
    options.plant.parameter_perturbation = 0.25;
    options.plant.internal_min_off_s = 3 * 3600.0;
    options.forecast.seed = seed + 1000;
    const Kpis k = RunClosedLoop(house, s, *rbc, options).value().kpis;
    ASSERT_NEAR(k.thermostat_estimate_known_hours, k.energy_known_hours, 1e-9);
    ASSERT_GT(k.cost_dkk, 1.0);
    // The estimate knows only the house file (not the plant's perturbed parameters, its
    // occupants or its slab); docs/kpis.md gives its error on the campaign.
    EXPECT_NEAR(k.thermostat_estimate_cost_dkk / k.cost_dkk, 1.0, 0.15);
    EXPECT_NEAR(k.thermostat_estimate_energy_kwh / k.energy_kwh, 1.0, 0.15);
    EXPECT_NEAR(k.cost_while_estimated_dkk, k.cost_dkk, 1e-9);
  }
}

}  // namespace
}  // namespace heatmpc
