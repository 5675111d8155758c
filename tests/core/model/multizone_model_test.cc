#include "core/model/multizone_model.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/common/units.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

MultiZoneModel DefaultModel(double sample_time_s = 900.0) {
  StatusOr<MultiZoneModel> model = MultiZoneModel::Create(testing::DefaultHouse(), sample_time_s);
  EXPECT_TRUE(model.ok()) << model.status().message();
  return *model;
}

MultiZoneInput AllOpen(const MultiZoneModel& m, double supply_c) {
  return {m.FlowsForValves(std::vector<bool>(m.room_count(), true)), KelvinFromCelsius(supply_c)};
}

TEST(MultiZoneModel, DefaultHouseHasElevenRoomsAndTwentyTwoStates) {
  MultiZoneModel m = DefaultModel();
  EXPECT_EQ(m.room_count(), 11);
  EXPECT_EQ(m.state_count(), 22);
  EXPECT_EQ(m.room_ids().front(), "0.1");
  EXPECT_EQ(m.room_ids().back(), "1.4");
  EXPECT_NEAR(m.area_weights().sum(), 1.0, 1e-12);
}

// docs/model-notes.md: Table 3.4's walls 20-22 are read as inter-floor walls.
TEST(MultiZoneModel, EveryInterFloorWallJoinsGroundFloorToFirstFloor) {
  const HouseConfig& house = testing::DefaultHouse();
  ASSERT_EQ(house.inner_walls.size(), 22u);
  for (const InnerWallConfig& w : house.inner_walls) {
    const RoomConfig& a = house.rooms[house.RoomIndex(w.room_a)];
    const RoomConfig& b = house.rooms[house.RoomIndex(w.room_b)];
    if (w.id >= 16) {
      EXPECT_EQ(a.floor, 0) << "wall " << w.id;
      EXPECT_EQ(b.floor, 1) << "wall " << w.id;
    } else {
      EXPECT_EQ(a.floor, b.floor) << "wall " << w.id;
    }
  }
}

// eq. 3.13-3.15: A_rc is symmetric and each row sums to minus the ambient conductance.
TEST(MultiZoneModel, RcMatrixIsSymmetricWithRowSumsEqualToMinusAmbientConductance) {
  const HouseConfig& house = testing::DefaultHouse();
  MultiZoneModel m = DefaultModel();
  EXPECT_LT((m.a_rc() - m.a_rc().transpose()).cwiseAbs().maxCoeff(), 1e-12);
  const int n = m.room_count();
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(m.a_rc().row(i).sum(), 0.0, 1e-9);
    EXPECT_NEAR(m.a_rc().row(n + i).sum(), -house.rooms[i].ambient_conductance_w_per_k, 1e-9);
  }
  // eq. 3.15's example: a_d,1 = -(U_w1 + U_w2 + U_w3 + U_w16 + U_f,0,1 + U_a,1).
  EXPECT_NEAR(m.a_rc()(n, n), -(16.1 + 54.6 + 54.6 + 54.6 + 188.0 + 3.83), 1e-9);
}

// Section 3.6.5: the 22 poles of A_d are real and lie in [0, 1).
TEST(MultiZoneModel, DiscretePolesAreRealAndInsideUnitInterval) {
  MultiZoneModel m = DefaultModel();
  Eigen::EigenSolver<Eigen::MatrixXd> solver(m.a_d());
  ASSERT_EQ(solver.info(), Eigen::Success);
  for (Eigen::Index i = 0; i < solver.eigenvalues().size(); ++i) {
    const std::complex<double> lambda = solver.eigenvalues()(i);
    EXPECT_NEAR(lambda.imag(), 0.0, 1e-9);
    EXPECT_GE(lambda.real(), -1e-12);
    EXPECT_LT(lambda.real(), 1.0);
  }
}

// Section 3.6.5: (A_d, B_d) controllable and (A_d, C_d) observable, rank 22. We use the
// Popov-Belevitch-Hautus test at every eigenvalue (rank [A_d - lambda I, B_d] = n), which is
// numerically sound where the Kalman matrix [B, AB, ..., A^21 B] is hopelessly graded.
int MinPbhRank(const Eigen::MatrixXd& a, const Eigen::MatrixXd& other, bool columns) {
  Eigen::EigenSolver<Eigen::MatrixXd> solver(a);
  const Eigen::Index n = a.rows();
  int min_rank = static_cast<int>(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double lambda = solver.eigenvalues()(i).real();
    const Eigen::MatrixXd shifted = a - lambda * Eigen::MatrixXd::Identity(n, n);
    Eigen::MatrixXd test;
    if (columns) {
      test.resize(n, n + other.cols());
      test << shifted, other;
    } else {
      test.resize(n + other.rows(), n);
      test << shifted, other;
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(test);
    const auto& s = svd.singularValues();
    int rank = 0;
    for (Eigen::Index k = 0; k < s.size(); ++k) rank += s(k) > 1e-10 * s(0);
    min_rank = std::min(min_rank, rank);
  }
  return min_rank;
}

TEST(MultiZoneModel, LinearPartIsControllableAndObservableWithRank22) {
  MultiZoneModel m = DefaultModel();
  // Scale B_d to kelvin per kW so both blocks have comparable magnitude.
  EXPECT_EQ(MinPbhRank(m.a_d(), 1000.0 * m.b_d(), true), 22);
  EXPECT_EQ(MinPbhRank(m.a_d(), m.c_d(), false), 22);
}

// eq. 3.23: the ZOH step equals a fine-step integration of the continuous model with the
// inputs held over the sample.
TEST(MultiZoneModel, ZeroOrderHoldMatchesFineStepIntegration) {
  MultiZoneModel m = DefaultModel();
  const int n = m.room_count();
  Eigen::VectorXd x(2 * n);
  for (int i = 0; i < 2 * n; ++i) x(i) = KelvinFromCelsius(18.0 + 0.5 * i);
  std::vector<bool> open(n);
  for (int i = 0; i < n; ++i) open[i] = (i % 3) != 0;
  const MultiZoneInput u{m.FlowsForValves(open), KelvinFromCelsius(32.0)};
  const Disturbance d{0.4, KelvinFromCelsius(-3.0)};
  const Eigen::VectorXd p = m.HeatInflowsW(x, u);  // held over the step (eq. 3.24)

  const Eigen::VectorXd zoh = m.Step(x, u, d);
  // Classical RK4 at 0.5 s: the fastest mode has a time constant of about 10 s.
  Eigen::VectorXd y = x;
  const double h = 0.5;
  for (int k = 0; k < 1800; ++k) {
    const Eigen::VectorXd k1 = m.Derivative(y, p, d);
    const Eigen::VectorXd k2 = m.Derivative(y + 0.5 * h * k1, p, d);
    const Eigen::VectorXd k3 = m.Derivative(y + 0.5 * h * k2, p, d);
    const Eigen::VectorXd k4 = m.Derivative(y + h * k3, p, d);
    y += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_LT((zoh - y).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(MultiZoneModel, DiscretisationAgreesWithThesisFormulaWhenAIsInvertible) {
  MultiZoneModel m = DefaultModel();
  const Eigen::MatrixXd n = Eigen::MatrixXd::Identity(22, 22);
  const Eigen::MatrixXd b_thesis = m.a().fullPivLu().solve((m.a_d() - n) * m.b());
  EXPECT_LT((b_thesis - m.b_d()).cwiseAbs().maxCoeff() / m.b_d().cwiseAbs().maxCoeff(), 1e-9);
}

// In steady state all heat put into the floors leaves through the outer walls (U_a).
TEST(MultiZoneModel, SteadyStateHeatInEqualsLossThroughOuterWalls) {
  const HouseConfig& house = testing::DefaultHouse();
  MultiZoneModel m = DefaultModel(3600.0);
  const int n = m.room_count();
  const MultiZoneInput u = AllOpen(m, 30.0);
  const Disturbance d{0.0, KelvinFromCelsius(0.0)};
  Eigen::VectorXd x = Eigen::VectorXd::Constant(2 * n, KelvinFromCelsius(20.0));
  // The slowest time constant is weeks; iterate the exact map to its fixed point instead.
  // x* = A_d x* + E_d d + B_d P(x*) is linear in x* for fixed u.
  const Eigen::MatrixXd jac = m.StateJacobian(u);
  const Eigen::VectorXd offset = m.Step(Eigen::VectorXd::Zero(2 * n), u, d);
  x = (Eigen::MatrixXd::Identity(2 * n, 2 * n) - jac).fullPivLu().solve(offset);
  EXPECT_LT((m.Step(x, u, d) - x).cwiseAbs().maxCoeff(), 1e-9);

  const double heat_in_w = m.HeatInflowsW(x, u).sum();
  double loss_w = 0.0;
  for (int i = 0; i < n; ++i) {
    loss_w += house.rooms[i].ambient_conductance_w_per_k * (x(n + i) - d.ambient_temperature_k);
  }
  EXPECT_GT(heat_in_w, 100.0);
  EXPECT_NEAR(heat_in_w, loss_w, 1e-6 * heat_in_w);
}

TEST(MultiZoneModel, StateJacobianMatchesFiniteDifferences) {
  MultiZoneModel m = DefaultModel();
  const int n = m.room_count();
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(2 * n, 292.0, 300.0);
  const MultiZoneInput u = AllOpen(m, 33.0);
  const Disturbance d{0.2, 270.0};
  const Eigen::MatrixXd jac = m.StateJacobian(u);
  for (int j = 0; j < 2 * n; ++j) {
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(2 * n);
    dx(j) = 1e-3;
    const Eigen::VectorXd column = (m.Step(x + dx, u, d) - m.Step(x - dx, u, d)) / 2e-3;
    EXPECT_LT((column - jac.col(j)).cwiseAbs().maxCoeff(), 1e-8) << "column " << j;
  }
}

// eq. 3.34 with every valve open and the floor at the supply temperature: only the return
// factors a_ij make P_h differ from zero.
TEST(MultiZoneModel, HeatConsumptionFollowsEquation334) {
  const HouseConfig& house = testing::DefaultHouse();
  MultiZoneModel m = DefaultModel();
  const int n = m.room_count();
  Eigen::VectorXd x = Eigen::VectorXd::Constant(2 * n, KelvinFromCelsius(25.0));
  const MultiZoneInput u = AllOpen(m, 35.0);
  double expected_w = 0.0;
  for (int i = 0; i < n; ++i) {
    const RoomConfig& r = house.rooms[i];
    expected_w += 4182.0 * r.nominal_flow_kg_per_s *
                  (KelvinFromCelsius(35.0) - r.return_factor * KelvinFromCelsius(25.0));
  }
  EXPECT_NEAR(m.HeatConsumptionW(x, u), expected_w, 1e-6);
  // Closed valves: no flow, no heat.
  const MultiZoneInput closed{Eigen::VectorXd::Zero(n), KelvinFromCelsius(35.0)};
  EXPECT_EQ(m.HeatConsumptionW(x, closed), 0.0);
  EXPECT_EQ(m.HeatInflowsW(x, closed).cwiseAbs().sum(), 0.0);
}

TEST(MultiZoneModel, RejectsInvalidHouse) {
  HouseConfig house = testing::DefaultHouse();
  house.rooms[2].air_capacity_j_per_k = -1.0;
  StatusOr<MultiZoneModel> model = MultiZoneModel::Create(house, 900.0);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.status().message().find("/rooms/2/air_capacity_j_per_k"), std::string::npos);
}

}  // namespace
}  // namespace heatmpc
