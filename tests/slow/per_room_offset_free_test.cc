// Offset-free per room (issue: every room at its reference): a plant whose room 0.7 loses
// 30 % more to the outdoors than the house file says (and whose slabs have two layers, the
// pipes in the lower one, as every plant twin's do), controlled by the MPC with the per-room
// upper layer planning on the house file's model. The EKF learns each room's heat
// disturbance and the plan takes it as a known input, so after the first days every room's
// mean error must be at least -0.05 K. Ten simulated days, about two minutes: slow suite.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/scenario/synthetic_winter.h"
#include "core/sim/closed_loop.h"
#include "core/sim/controller_factory.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

TEST(PerRoomOffsetFree, ALeakyRoomEndsAtItsReference) {
  HouseConfig model = testing::DefaultHouse();
  model.flex_mpc.upper_layer = UpperLayer::kPerRoom;
  HouseConfig plant_house = model;
  int leaky = -1;
  for (size_t i = 0; i < plant_house.rooms.size(); ++i) {
    if (plant_house.rooms[i].id == "0.7") leaky = static_cast<int>(i);
  }
  ASSERT_GE(leaky, 0);
  plant_house.rooms[leaky].ambient_conductance_w_per_k *= 1.3;
  SyntheticWinterOptions o;
  o.days = 10;
  Scenario s = GenerateSyntheticWinter(o);
  s.references = UniformReferences(static_cast<int>(model.rooms.size()), s.start_time_s, 21.0);
  std::unique_ptr<Controller> controller = MakeController("mpc", model).value();
  ClosedLoopOptions options;
  options.plant.seed = 7;
  options.plant.parameter_perturbation = 0.0;  // the one known mismatch, nothing else
  options.plant.internal_min_off_s = 3 * 3600.0;
  options.forecast.seed = 1007;
  StatusOr<ClosedLoopResult> r = RunClosedLoop(plant_house, s, *controller, options);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Kpis& k = r->kpis;
  // Judge the last five days from the plant's true temperatures: the disturbance
  // estimates need the first ones to settle.
  const int n = static_cast<int>(model.rooms.size());
  std::vector<double> error_sum_k(n, 0.0);
  int rows = 0;
  for (const TimeSeriesRow& row : r->rows) {
    if (row.time_s < s.start_time_s + 5 * 86400) continue;
    for (int i = 0; i < n; ++i) error_sum_k[i] += row.room_temperature_k[i] - row.reference_k[i];
    ++rows;
  }
  ASSERT_GT(rows, 4 * 96);
  for (int i = 0; i < n; ++i) {
    const double mean_k = error_sum_k[i] / rows;
    std::printf("room %s: mean error over days 6-10 %+.3f K (whole run %+.3f K)\n",
                model.rooms[i].id.c_str(), mean_k, k.mean_error_k_per_room[i]);
    EXPECT_GE(mean_k, -0.05) << "room " << model.rooms[i].id;
  }
  EXPECT_EQ(k.fallback_steps, 0);
}

}  // namespace
}  // namespace heatmpc
