#include "core/model/single_zone_model.h"

#include <gtest/gtest.h>

#include "core/common/units.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

TEST(SingleZoneModel, ZeroOrderHoldMatchesFineStepIntegration) {
  StatusOr<SingleZoneModel> m = SingleZoneModel::Create(testing::DefaultHouse().single_zone, 3600);
  ASSERT_TRUE(m.ok());
  const Eigen::Vector2d x(KelvinFromCelsius(24.0), KelvinFromCelsius(20.5));
  const Disturbance d{0.3, KelvinFromCelsius(-2.0)};
  const double p_h_w = 2500.0;
  Eigen::Vector2d y = x;
  const double h = 1.0;
  auto derivative = [&](const Eigen::Vector2d& s) {
    return Eigen::Vector2d(m->a() * s + m->b() * p_h_w + m->e() * d.AsVector());
  };
  for (int k = 0; k < 3600; ++k) {
    const Eigen::Vector2d k1 = derivative(y), k2 = derivative(y + 0.5 * h * k1);
    const Eigen::Vector2d k3 = derivative(y + 0.5 * h * k2), k4 = derivative(y + h * k3);
    y += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_LT((m->Step(x, p_h_w, d) - y).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(SingleZoneModel, SteadyStateHeatEqualsAmbientLoss) {
  const SingleZoneConfig& s = testing::DefaultHouse().single_zone;
  StatusOr<SingleZoneModel> m = SingleZoneModel::Create(s, 3600);
  ASSERT_TRUE(m.ok());
  const Disturbance d{0.0, KelvinFromCelsius(0.0)};
  const double p_h_w = 2080.0;
  const Eigen::Vector2d offset = m->Step(Eigen::Vector2d::Zero(), p_h_w, d);
  const Eigen::Vector2d x = (Eigen::Matrix2d::Identity() - m->a_d()).inverse() * offset;
  // Heat in = U_a (T_r - T_a): 2080 W over 104 W/K is 20 K above ambient.
  EXPECT_NEAR(x(1) - d.ambient_temperature_k, p_h_w / s.ambient_conductance_w_per_k, 1e-6);
  EXPECT_GT(x(0), x(1));  // the floor is warmer than the air it heats
}

TEST(SingleZoneModel, RejectsNonPositiveParameters) {
  SingleZoneConfig s = testing::DefaultHouse().single_zone;
  s.floor_conductance_w_per_k = 0.0;
  EXPECT_FALSE(SingleZoneModel::Create(s, 3600).ok());
  EXPECT_FALSE(SingleZoneModel::Create(testing::DefaultHouse().single_zone, 0.0).ok());
}

}  // namespace
}  // namespace heatmpc
