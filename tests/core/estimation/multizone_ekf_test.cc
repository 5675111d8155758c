#include "core/estimation/multizone_ekf.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "core/common/units.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

// Data simulated from the model itself with process and sensor noise (fixed seed), with
// valves and supply temperature varying as a controller would vary them.
class SimulatedHouse {
 public:
  SimulatedHouse(const MultiZoneModel& model, double process_std_k, double sensor_std_k,
                 uint64_t seed)
      : model_(model), process_(0.0, process_std_k), sensor_(0.0, sensor_std_k), rng_(seed) {
    const int n = model.room_count();
    x_.resize(2 * n);
    x_.head(n).setConstant(KelvinFromCelsius(24.0));
    x_.tail(n).setConstant(KelvinFromCelsius(21.0));
  }
  const Eigen::VectorXd& state() const { return x_; }
  // Inputs for step k: valves switch a few times a day, supply temperature follows a cycle.
  MultiZoneInput Input(int k) {
    const int n = model_.room_count();
    if (k % 16 == 0) {
      open_.assign(n, false);
      for (int i = 0; i < n; ++i) open_[i] = valve_(rng_);
    }
    const double supply_c = 28.0 + 4.0 * std::sin(2.0 * M_PI * k / 96.0);
    return {model_.FlowsForValves(open_), KelvinFromCelsius(supply_c)};
  }
  Disturbance Weather(int k) const {
    const double hour = std::fmod(k * 0.25, 24.0);
    const double sun = std::max(0.0, std::sin(M_PI * (hour - 8.0) / 8.0)) * 0.3;
    return {hour > 8.0 && hour < 16.0 ? sun : 0.0,
            KelvinFromCelsius(1.0 + 3.0 * std::sin(2.0 * M_PI * (hour - 9.0) / 24.0))};
  }
  void Advance(const MultiZoneInput& u, const Disturbance& d) {
    x_ = model_.Step(x_, u, d);
    for (Eigen::Index i = 0; i < x_.size(); ++i) x_(i) += process_(rng_);
  }
  RoomTemperatureMeasurement Measure() {
    const int n = model_.room_count();
    RoomTemperatureMeasurement y{x_.tail(n), std::vector<bool>(n, true)};
    for (int i = 0; i < n; ++i) y.temperature_k(i) += sensor_(rng_);
    return y;
  }

 private:
  const MultiZoneModel& model_;
  std::normal_distribution<double> process_, sensor_;
  std::bernoulli_distribution valve_{0.6};
  std::mt19937_64 rng_;
  std::vector<bool> open_;
  Eigen::VectorXd x_;
};

HouseConfig HouseWithNoise(double process_var, double sensor_var) {
  HouseConfig house = testing::DefaultHouse();
  house.ekf.floor_process_variance_k2 = process_var;
  house.ekf.room_process_variance_k2 = process_var;
  house.ekf.measurement_variance_k2 = sensor_var;
  house.ekf.heat_disturbance_variance_w2 = 0.0;  // the thesis's filter
  return house;
}

// Offset-free estimation: with per-room heat disturbances in the state, the augmented pair
// (A_aug, C_aug) must be detectable. The disturbances add eigenvalues at 1 and A_d is
// stable, so that is the Hautus condition at lambda = 1: rank [A_d - I, G_d; C_d, 0] = 3N
// (Pannocchia & Rawlings 2003, Lemma 1). Checked at all valves closed and all open.
TEST(MultiZoneEkf, AugmentedPairIsDetectable) {
  StatusOr<MultiZoneEkf> ekf = MultiZoneEkf::Create(testing::DefaultHouse());
  ASSERT_TRUE(ekf.ok());
  const MultiZoneModel& m = ekf->model();
  const int n = m.room_count();
  ASSERT_EQ(ekf->disturbance_count(), n) << "the default house estimates disturbances";
  for (bool open : {false, true}) {
    const MultiZoneInput u{m.FlowsForValves(std::vector<bool>(n, open)), KelvinFromCelsius(30.0)};
    const Eigen::MatrixXd a = m.StateJacobian(u);
    Eigen::MatrixXd hautus = Eigen::MatrixXd::Zero(3 * n, 3 * n);
    hautus.topLeftCorner(2 * n, 2 * n) = a - Eigen::MatrixXd::Identity(2 * n, 2 * n);
    hautus.topRightCorner(2 * n, n) = m.g_d();
    hautus.bottomLeftCorner(n, 2 * n) = m.c_d();
    Eigen::FullPivLU<Eigen::MatrixXd> lu(hautus);
    lu.setThreshold(1e-10);
    EXPECT_EQ(lu.rank(), 3 * n) << (open ? "valves open" : "valves closed");
    // And A_d itself is stable, so 1 is the only eigenvalue that needs the condition.
    EXPECT_LT(a.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  }
}

// A room that receives less heat than modelled (a slab with two layers, a draught) and one
// that receives more (occupants): the augmented filter learns both, within 30 W, and its
// one-step predictions are unbiased.
TEST(MultiZoneEkf, LearnsPersistentPerRoomHeatErrorsAndPredictsWithoutBias) {
  // A filter whose state noise is that of a real house (0.05 K per step, not the thesis's
  // 1 K, which lets the floor states soak up any error).
  const double sensor_std = 0.05, state_var = 0.05 * 0.05;
  HouseConfig augmented_house = HouseWithNoise(state_var, sensor_std * sensor_std);
  augmented_house.ekf.heat_disturbance_variance_w2 = 100.0;
  StatusOr<MultiZoneEkf> ekf = MultiZoneEkf::Create(augmented_house);
  ASSERT_TRUE(ekf.ok());
  const MultiZoneModel& m = ekf->model();
  const int n = m.room_count();
  Eigen::VectorXd true_heat_w = Eigen::VectorXd::Zero(n);
  true_heat_w(n - 3) = -150.0;                   // upstairs room short of heat
  true_heat_w(2) = 80.0;                         // a ground-floor room with occupants
  SimulatedHouse house(m, 1e-6, sensor_std, 3);  // inputs and weather only
  Eigen::VectorXd truth = house.state();
  EstimatorState state = ekf->InitialState(0);
  state.mean.head(2 * n) = truth;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, sensor_std);
  Eigen::VectorXd bias = Eigen::VectorXd::Zero(n);
  const int days = 6, steps = days * 96, scored_from = 4 * 96;
  for (int k = 0; k < steps; ++k) {
    RoomTemperatureMeasurement y{truth.tail(n), std::vector<bool>(n, true)};
    for (int i = 0; i < n; ++i) y.temperature_k(i) += noise(rng);
    if (k >= scored_from) {
      // One-step prediction error of the room temperatures, before the update.
      bias += (state.mean.segment(n, n) - truth.tail(n)) / (steps - scored_from);
    }
    ASSERT_TRUE(ekf->Correct(y, &state).ok());
    const MultiZoneInput u = house.Input(k);
    const Disturbance d = house.Weather(k);
    ASSERT_TRUE(ekf->Predict(u, d, &state).ok());
    truth = m.Step(truth, u, d) + m.g_d() * true_heat_w;
  }
  const Eigen::VectorXd learnt = ekf->HeatDisturbanceW(state);
  for (int i : {n - 3, 2}) {
    EXPECT_NEAR(learnt(i), true_heat_w(i), 30.0) << "room " << m.room_ids()[i];
    EXPECT_LT(std::abs(bias(i)), 0.02) << "room " << m.room_ids()[i];
  }
}

// A house's learnt daily gains are a known input of the time update, by UTC hour; without
// them the update is what it always was.
TEST(MultiZoneEkf, DailyGainsEnterTheTimeUpdateAtTheirHour) {
  HouseConfig house = testing::DefaultHouse();
  StatusOr<MultiZoneEkf> plain = MultiZoneEkf::Create(house);
  house.rooms[0].daily_gains_w.assign(kDailyGainHours, 0.0);
  house.rooms[0].daily_gains_w[17] = 900.0;
  StatusOr<MultiZoneEkf> gains = MultiZoneEkf::Create(house);
  ASSERT_TRUE(plain.ok() && gains.ok());
  const int n = plain->model().room_count();
  const MultiZoneInput u{Eigen::VectorXd::Zero(n), KelvinFromCelsius(30.0)};
  const Disturbance d{0.0, KelvinFromCelsius(0.0)};
  for (int hour : {16, 17}) {
    EstimatorState a = plain->InitialState(1609459200 + hour * 3600);
    EstimatorState b = gains->InitialState(a.time_s);
    ASSERT_TRUE(plain->Predict(u, d, &a).ok() && gains->Predict(u, d, &b).ok());
    const Eigen::VectorXd expected = hour == 17
                                         ? Eigen::VectorXd(gains->model().g_d().col(0) * 900.0)
                                         : Eigen::VectorXd::Zero(2 * n);
    EXPECT_LT((b.mean.head(2 * n) - a.mean.head(2 * n) - expected).norm(), 1e-9) << hour;
    EXPECT_EQ(a.covariance, b.covariance);
  }
}

TEST(MultiZoneEkf, AStateStoredWithoutDisturbancesIsExtended) {
  StatusOr<MultiZoneEkf> ekf = MultiZoneEkf::Create(testing::DefaultHouse());
  ASSERT_TRUE(ekf.ok());
  const int n = ekf->model().room_count();
  EstimatorState old;
  old.mean = Eigen::VectorXd::Constant(2 * n, KelvinFromCelsius(21.0));
  old.covariance = 0.5 * Eigen::MatrixXd::Identity(2 * n, 2 * n);
  EstimatorState upgraded = old;
  ASSERT_TRUE(ekf->Upgrade(&upgraded));
  EXPECT_EQ(upgraded.mean.size(), 3 * n);
  EXPECT_EQ(upgraded.mean.head(2 * n), old.mean);
  EXPECT_EQ(upgraded.covariance.topLeftCorner(2 * n, 2 * n), old.covariance);
  EXPECT_TRUE(ekf->HeatDisturbanceW(upgraded).isZero());
  EXPECT_FALSE(ekf->Upgrade(&upgraded)) << "already extended";
}

TEST(MultiZoneEkf, ConvergesFromFloorTemperaturesThreeKelvinWrongWithinADay) {
  const double process_std = 0.01, sensor_std = 0.1;
  StatusOr<MultiZoneEkf> ekf =
      MultiZoneEkf::Create(HouseWithNoise(process_std * process_std, sensor_std * sensor_std));
  ASSERT_TRUE(ekf.ok());
  const MultiZoneModel& m = ekf->model();
  const int n = m.room_count();
  SimulatedHouse house(m, process_std, sensor_std, 42);

  EstimatorState state = ekf->InitialState(0);
  state.mean = house.state();
  state.mean.head(n).array() += 3.0;                           // every floor 3 K too warm
  state.covariance = Eigen::MatrixXd::Identity(2 * n, 2 * n);  // thesis P_0 = I

  for (int k = 0; k < 96; ++k) {  // one day of 15-minute steps
    ASSERT_TRUE(ekf->Correct(house.Measure(), &state).ok());
    const MultiZoneInput u = house.Input(k);
    const Disturbance d = house.Weather(k);
    ASSERT_TRUE(ekf->Predict(u, d, &state).ok());
    house.Advance(u, d);
  }
  const Eigen::VectorXd floor_error = (state.mean - house.state()).head(n);
  EXPECT_LT(floor_error.cwiseAbs().maxCoeff(), 0.5) << floor_error.transpose();
  EXPECT_EQ(state.time_s, 96 * 900);
}

// Appendix A.6 (eqs. A.70-A.71): for a white sequence of N samples the number of sign
// changes is B(N-1, 1/2), approximately N((N-1)/2, (N-1)/4).
TEST(MultiZoneEkf, InnovationsPassSignChangeWhitenessTest) {
  const double process_std = 0.02, sensor_std = 0.1;
  StatusOr<MultiZoneEkf> ekf =
      MultiZoneEkf::Create(HouseWithNoise(process_std * process_std, sensor_std * sensor_std));
  ASSERT_TRUE(ekf.ok());
  const MultiZoneModel& m = ekf->model();
  const int n = m.room_count();
  SimulatedHouse house(m, process_std, sensor_std, 7);
  // The filter starts at the true state, so its initial covariance is small too: the test
  // is about the innovations of a filter whose noise model is right, not about transients.
  EstimatorState state = ekf->InitialState(0);
  state.mean = house.state();
  state.covariance *= process_std * process_std;

  const int burn_in = 10 * 96, samples = 20 * 96;
  std::vector<std::vector<double>> residuals(n);
  for (int k = 0; k < burn_in + samples; ++k) {
    Innovation innovation;
    ASSERT_TRUE(ekf->Correct(house.Measure(), &state, &innovation).ok());
    if (k >= burn_in) {
      for (int i = 0; i < n; ++i) residuals[i].push_back(innovation.residual_k(i));
    }
    const MultiZoneInput u = house.Input(k);
    const Disturbance d = house.Weather(k);
    ASSERT_TRUE(ekf->Predict(u, d, &state).ok());
    house.Advance(u, d);
  }
  const double mean_changes = (samples - 1) / 2.0, sd_changes = std::sqrt((samples - 1) / 4.0);
  for (int i = 0; i < n; ++i) {
    int changes = 0;
    for (int k = 1; k < samples; ++k) changes += (residuals[i][k] > 0) != (residuals[i][k - 1] > 0);
    const double z = (changes - mean_changes) / sd_changes;
    // Two-sided 99 % bound per room.
    EXPECT_LT(std::abs(z), 2.576) << "room " << m.room_ids()[i] << ": " << changes
                                  << " sign changes of " << samples - 1;
  }
}

TEST(MultiZoneEkf, CovarianceStaysSymmetricPositiveDefiniteOverThirtyDays) {
  StatusOr<MultiZoneEkf> ekf = MultiZoneEkf::Create(testing::DefaultHouse());  // thesis Q=R=I
  ASSERT_TRUE(ekf.ok());
  const MultiZoneModel& m = ekf->model();
  SimulatedHouse house(m, 0.05, 0.3, 3);
  EstimatorState state = ekf->InitialState(0);
  for (int k = 0; k < 30 * 96; ++k) {
    RoomTemperatureMeasurement y = house.Measure();
    if (k % 7 == 0) y.present[k % m.room_count()] = false;  // an occasional missing sensor
    ASSERT_TRUE(ekf->Correct(y, &state).ok());
    const MultiZoneInput u = house.Input(k);
    const Disturbance d = house.Weather(k);
    ASSERT_TRUE(ekf->Predict(u, d, &state).ok());
    house.Advance(u, d);
    ASSERT_EQ(state.covariance, state.covariance.transpose()) << "step " << k;
    if (k % 96 == 95) {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(state.covariance);
      ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << "day " << k / 96;
    }
  }
  EXPECT_TRUE(state.mean.allFinite());
}

TEST(MultiZoneEkf, MissingRoomSensorSkipsOnlyThatRoomsUpdate) {
  StatusOr<MultiZoneEkf> ekf = MultiZoneEkf::Create(testing::DefaultHouse());
  ASSERT_TRUE(ekf.ok());
  const int n = ekf->model().room_count();
  EstimatorState state = ekf->InitialState(0);
  RoomTemperatureMeasurement y{Eigen::VectorXd::Constant(n, KelvinFromCelsius(22.0)),
                               std::vector<bool>(n, true)};
  y.present[4] = false;
  y.temperature_k(4) = std::nan("");  // ignored: not present
  Innovation innovation;
  ASSERT_TRUE(ekf->Correct(y, &state, &innovation).ok());
  EXPECT_EQ(innovation.rooms.size(), static_cast<size_t>(n - 1));
  // Measured rooms moved towards 22 C; the unmeasured room only through correlation (none
  // at P_0 = I), so it keeps its prior and its prior variance.
  EXPECT_GT(state.mean(n + 0), KelvinFromCelsius(20.5));
  EXPECT_DOUBLE_EQ(state.mean(n + 4), KelvinFromCelsius(20.0));
  EXPECT_DOUBLE_EQ(state.covariance(n + 4, n + 4), 1.0);
  EXPECT_LT(state.covariance(n + 0, n + 0), 1.0);

  // No room at all: nothing changes.
  EstimatorState before = ekf->InitialState(0);
  EstimatorState after = before;
  ASSERT_TRUE(ekf->Correct({y.temperature_k, std::vector<bool>(n, false)}, &after).ok());
  EXPECT_TRUE(after == before);
}

TEST(MultiZoneEkf, RejectsNonFiniteValuesWithoutChangingTheState) {
  StatusOr<MultiZoneEkf> ekf = MultiZoneEkf::Create(testing::DefaultHouse());
  ASSERT_TRUE(ekf.ok());
  const MultiZoneModel& m = ekf->model();
  const int n = m.room_count();
  const EstimatorState original = ekf->InitialState(100);
  EstimatorState state = original;
  RoomTemperatureMeasurement y{Eigen::VectorXd::Constant(n, 294.0), std::vector<bool>(n, true)};
  y.temperature_k(2) = std::numeric_limits<double>::infinity();
  Status s = ekf->Correct(y, &state);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("0.3"), std::string::npos);
  EXPECT_TRUE(state == original);

  MultiZoneInput u{m.FlowsForValves(std::vector<bool>(n, true)), std::nan("")};
  EXPECT_EQ(ekf->Predict(u, {0.0, 273.0}, &state).code(), StatusCode::kInvalidArgument);
  u.supply_temperature_k = 303.0;
  EXPECT_EQ(ekf->Predict(u, {std::nan(""), 273.0}, &state).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(state == original);

  // A second correction at the same time would double-count the measurement.
  y.temperature_k(2) = 294.0;
  ASSERT_TRUE(ekf->Correct(y, &state).ok());
  EXPECT_EQ(ekf->Correct(y, &state).code(), StatusCode::kFailedPrecondition);
}

TEST(EstimatorState, RoundTripsBitForBit) {
  StatusOr<MultiZoneEkf> ekf = MultiZoneEkf::Create(testing::DefaultHouse());
  ASSERT_TRUE(ekf.ok());
  const MultiZoneModel& m = ekf->model();
  SimulatedHouse house(m, 0.05, 0.2, 11);
  EstimatorState state = ekf->InitialState(1609459200);
  for (int k = 0; k < 50; ++k) {
    ASSERT_TRUE(ekf->Correct(house.Measure(), &state).ok());
    const MultiZoneInput u = house.Input(k);
    ASSERT_TRUE(ekf->Predict(u, house.Weather(k), &state).ok());
    house.Advance(u, house.Weather(k));
  }
  StatusOr<EstimatorState> restored = DecodeEstimatorState(EncodeEstimatorState(state));
  ASSERT_TRUE(restored.ok()) << restored.status().message();
  EXPECT_TRUE(*restored == state);

  // A restored filter continues exactly as the original would have.
  EstimatorState a = state, b = *restored;
  const MultiZoneInput u = house.Input(50);
  RoomTemperatureMeasurement y = house.Measure();
  ASSERT_TRUE(ekf->Correct(y, &a).ok() && ekf->Correct(y, &b).ok());
  ASSERT_TRUE(ekf->Predict(u, house.Weather(50), &a).ok());
  ASSERT_TRUE(ekf->Predict(u, house.Weather(50), &b).ok());
  EXPECT_TRUE(a == b);
}

TEST(EstimatorState, DecodeRejectsDamagedText) {
  EXPECT_FALSE(DecodeEstimatorState("").ok());
  EXPECT_FALSE(DecodeEstimatorState("v2 0 0 1 0x1p+0 0x1p+0").ok());
  EXPECT_FALSE(DecodeEstimatorState("v1 0 0 2 0x1p+0 0x1p+0").ok());    // truncated
  EXPECT_FALSE(DecodeEstimatorState("v1 0 0 1 0x1p+0 0x1p+0 7").ok());  // trailing
  EXPECT_FALSE(DecodeEstimatorState("v1 0 0 1 nan 0x1p+0").ok());       // non-finite
  EXPECT_TRUE(DecodeEstimatorState("v1 5 1 1 0x1.2p+8 0x1p+0").ok());
}

}  // namespace
}  // namespace heatmpc
