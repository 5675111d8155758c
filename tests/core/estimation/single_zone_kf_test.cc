#include "core/estimation/single_zone_kf.h"

#include <gtest/gtest.h>

#include <random>

#include "core/common/units.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

TEST(SingleZoneKf, TracksTheMeanRoomTemperatureAndRecoversTheFloor) {
  HouseConfig house = testing::DefaultHouse();
  house.kf.floor_process_variance_k2 = 1e-4;
  house.kf.room_process_variance_k2 = 1e-4;
  house.kf.measurement_variance_k2 = 0.01;
  StatusOr<SingleZoneKf> kf = SingleZoneKf::Create(house);
  ASSERT_TRUE(kf.ok());
  std::mt19937_64 rng(5);
  std::normal_distribution<double> process(0.0, 0.01), sensor(0.0, 0.1);
  Eigen::Vector2d truth(KelvinFromCelsius(25.0), KelvinFromCelsius(21.0));
  EstimatorState state = kf->InitialState(0);  // 20 C everywhere: floor 5 K off
  for (int k = 0; k < 72; ++k) {               // three days of hourly steps
    const Disturbance d{0.0, KelvinFromCelsius(0.0)};
    const double heat_w = 2200.0 + 400.0 * std::sin(k / 4.0);
    ASSERT_TRUE(kf->Correct(truth(1) + sensor(rng), &state).ok());
    ASSERT_TRUE(kf->Predict(heat_w, d, &state).ok());
    truth = kf->model().Step(truth, heat_w, d);
    truth += Eigen::Vector2d(process(rng), process(rng));
  }
  EXPECT_NEAR(state.mean(1), truth(1), 0.2);
  EXPECT_NEAR(state.mean(0), truth(0), 0.5);
  EXPECT_EQ(state.time_s, 72 * 3600);
}

TEST(SingleZoneKf, RejectsNonFiniteInputs) {
  StatusOr<SingleZoneKf> kf = SingleZoneKf::Create(testing::DefaultHouse());
  ASSERT_TRUE(kf.ok());
  EstimatorState state = kf->InitialState(0);
  const EstimatorState original = state;
  EXPECT_FALSE(kf->Correct(std::nan(""), &state).ok());
  EXPECT_FALSE(kf->Predict(std::numeric_limits<double>::infinity(), {0, 273}, &state).ok());
  EXPECT_TRUE(state == original);
}

// eq. 7.3 and eq. 7.4.
TEST(SingleZoneKf, InputsFollowEquations73And74) {
  EXPECT_NEAR(HeatPowerFromWaterW(4182.0, 0.0648, 308.15, 298.15), 4182.0 * 0.0648 * 10.0, 1e-9);
  const Eigen::Vector3d t(290.0, 292.0, 300.0);
  const Eigen::Vector3d w(0.5, 0.25, 0.25);
  EXPECT_NEAR(*AreaWeightedMeanK(t, {true, true, true}, w), 293.0, 1e-12);
  // A missing room drops out and the rest are renormalised.
  EXPECT_NEAR(*AreaWeightedMeanK(t, {true, false, true}, w), (0.5 * 290 + 0.25 * 300) / 0.75,
              1e-12);
  EXPECT_FALSE(AreaWeightedMeanK(t, {false, false, false}, w).has_value());
}

}  // namespace
}  // namespace heatmpc
