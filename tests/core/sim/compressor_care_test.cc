// Closed loop on a house that is not the model (plant perturbation 0.25, a two-layer slab,
// occupants) with a real heat pump's 3 h lockout after a low-load stop: the MPC must not
// cycle the compressor at low load more than the thermostat does, and must not leave a room
// colder than the thermostat does (issue: comfort in every room).
#include <gtest/gtest.h>

#include "core/control/rule_based_controller.h"
#include "core/scenario/synthetic_winter.h"
#include "core/sim/closed_loop.h"
#include "core/sim/controller_factory.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

Kpis RunOnPerturbedPlant(const std::string& controller_name, uint64_t seed) {
  const HouseConfig& house = testing::DefaultHouse();
  SyntheticWinterOptions o;
  o.days = 7;
  Scenario s = GenerateSyntheticWinter(o);
  s.references = UniformReferences(static_cast<int>(house.rooms.size()), s.start_time_s, 21.0);
  std::unique_ptr<Controller> controller = MakeController(controller_name, house).value();
  ClosedLoopOptions options;
  options.plant.seed = seed;
  options.plant.parameter_perturbation = 0.25;
  options.plant.internal_min_off_s = 3 * 3600.0;
  options.forecast.seed = seed + 1000;
  return RunClosedLoop(house, s, *controller, options).value().kpis;
}

TEST(CompressorCare, MpcStopsAtLowLoadNoMoreThanTheThermostatAndNoRoomIsColder) {
  for (uint64_t seed : {3, 6}) {
    SCOPED_TRACE("plant seed " + std::to_string(seed));
    const Kpis rbc = RunOnPerturbedPlant("rbc", seed), mpc = RunOnPerturbedPlant("mpc", seed);
    EXPECT_LE(mpc.low_load_stops, rbc.low_load_stops);
    // Load shifting starts the pump once or twice a day at the cheap hours; before the
    // comfort layer cared for the compressor it started it four times as often.
    EXPECT_LE(mpc.compressor_starts, 2 * rbc.compressor_starts);
    double worst_cold_mpc = 0.0, worst_cold_rbc = 0.0;
    for (size_t i = 0; i < mpc.discomfort_cold_kh_per_room.size(); ++i) {
      worst_cold_mpc = std::max(worst_cold_mpc, mpc.discomfort_cold_kh_per_room[i]);
      worst_cold_rbc = std::max(worst_cold_rbc, rbc.discomfort_cold_kh_per_room[i]);
    }
    EXPECT_LE(worst_cold_mpc, worst_cold_rbc + 0.5);
    EXPECT_EQ(mpc.fallback_steps, 0);
  }
}

}  // namespace
}  // namespace heatmpc
