#include "core/identification/identification.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "core/common/units.h"
#include "core/model/heat_pump_model.h"
#include "core/model/multizone_model.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

// The first three ground-floor rooms of the thesis house and the walls between them: small
// enough to fit in a second.
HouseConfig ThreeRoomHouse() { return testing::DefaultHouseFirstRooms(3); }

// `truth` simulated by the controller's own model with a varied heating pattern, sensor
// noise noise_k, every room measured.
IdentificationData Simulate(const HouseConfig& truth, int days, double noise_k, uint64_t seed,
                            bool sun = true) {
  const MultiZoneModel model = MultiZoneModel::Create(truth, 900.0).value();
  const int n = model.room_count();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_int_distribution<int> coin(0, 3);
  IdentificationData data;
  for (const RoomConfig& r : truth.rooms) data.room_ids.push_back(r.id);
  data.source = "test";
  Eigen::VectorXd x = Eigen::VectorXd::Constant(2 * n, KelvinFromCelsius(21.0));
  std::vector<bool> valves(n, false);
  for (int k = 0; k < days * 96; ++k) {
    const double hour = (k % 96) / 4.0;
    IdentificationSample s;
    s.time_s = 1609459200 + 900 * k;
    for (int i = 0; i < n; ++i) s.room_temperature_k.push_back(x(n + i) + noise_k * noise(rng));
    s.outdoor_temperature_k = KelvinFromCelsius(2.0 + 4.0 * std::sin(2 * M_PI * (hour - 9) / 24));
    s.solar_irradiance_w_m2 = sun ? std::max(0.0, 500.0 * std::sin(M_PI * (hour - 8) / 8)) : 0.0;
    if (k % 8 == 0) {
      for (int i = 0; i < n; ++i) valves[i] = coin(rng) != 0;
    }
    s.valves_open = valves;
    s.heat_pump_on = (k / 16) % 3 != 2;
    s.supply_temperature_k = KelvinFromCelsius(s.heat_pump_on ? 30.0 : 22.0);
    MultiZoneInput u{model.FlowsForValves(valves), s.supply_temperature_k};
    if (!s.heat_pump_on) u.flow_kg_per_s.setZero();
    if (s.heat_pump_on) s.heat_w = model.HeatConsumptionW(x, u);  // eq. 3.34
    x = model.Step(x, u, {s.solar_irradiance_w_m2 / 1000.0, s.outdoor_temperature_k});
    if (model.has_daily_gains()) x += model.g_d() * model.DailyGainsW(s.time_s);
    data.samples.push_back(s);
  }
  return data;
}

IdentificationOptions ShortOptions() {
  IdentificationOptions o;
  o.holdout_s = 2 * 86400.0;
  o.min_fit_s = 2 * 86400.0;
  return o;
}

HouseConfig Perturbed(HouseConfig house) {
  const double factors[] = {1.3, 0.75, 1.25, 0.7, 1.35, 0.8};
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    RoomConfig& r = house.rooms[i];
    r.floor_capacity_j_per_k *= factors[i % 6];
    r.air_capacity_j_per_k *= factors[(i + 1) % 6];
    r.floor_conductance_w_per_k *= factors[(i + 2) % 6];
    r.ambient_conductance_w_per_k *= factors[(i + 3) % 6];
    r.solar_gain_w *= factors[(i + 4) % 6];
    r.floor_bias = std::min(1.0, r.floor_bias * factors[(i + 5) % 6]);
  }
  return house;
}

TEST(Identification, LearnsAPerturbedHouseAndPredictsBetter) {
  const HouseConfig prior = ThreeRoomHouse();
  const IdentificationData data = Simulate(Perturbed(prior), 6, 0.05, 7);
  StatusOr<IdentificationResult> r = Identify(prior, data, ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->accepted) << r->reason;
  EXPECT_LT(r->fit.fit_rms_new_k, 0.5 * r->fit.fit_rms_old_k);
  ASSERT_EQ(r->rooms.size(), 3u);
  for (const RoomPredictionRms& room : r->rooms) {
    ASSERT_EQ(room.new_rms_k.size(), 3u);
    EXPECT_LT(room.new_rms_k[2], room.old_rms_k[2]) << room.room_id;
    EXPECT_GT(room.predictions, 0);
  }
  // Every fitted parameter is named by its house-file pointer and has a standard error.
  ASSERT_FALSE(r->parameters.empty());
  EXPECT_EQ(r->parameters[0].path, "/rooms/0/floor_capacity_j_per_k");
  for (const IdentifiedParameter& p : r->parameters) {
    EXPECT_GT(p.new_value, 0.0) << p.path;  // no gains profile: every value is positive
    EXPECT_TRUE(std::isfinite(p.std_error)) << p.path;
  }
  EXPECT_TRUE(ValidateHouse(r->house).empty());
  EXPECT_EQ(r->fit_samples + r->holdout_samples, static_cast<int>(data.samples.size()));
}

// The report's chart data: per room the measured temperatures of the holdout and the old
// and the new house's predictions, each a 24 h open-loop run from the filter's estimate at
// the holdout's start and every 24 h after; the fitted house's runs follow the measurement
// closer.
TEST(Identification, KeepsMeasuredAgainstPredictedOnTheHeldOutDays) {
  const HouseConfig prior = ThreeRoomHouse();
  const IdentificationData data = Simulate(Perturbed(prior), 6, 0.05, 7);
  StatusOr<IdentificationResult> r = Identify(prior, data, ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->holdout_sample_time_s, 900.0);
  EXPECT_EQ(r->holdout_origin_every_s, 86400.0) << "origins every longest horizon";
  ASSERT_EQ(r->holdout_series.size(), 3u);
  const int fit_end = r->fit_samples;
  for (size_t i = 0; i < 3; ++i) {
    const IdentificationResult::RoomHoldoutSeries& room = r->holdout_series[i];
    EXPECT_EQ(room.room_id, prior.rooms[i].id);
    ASSERT_EQ(room.measured_k.size(), static_cast<size_t>(r->holdout_samples));
    ASSERT_EQ(room.old_k.size(), room.measured_k.size());
    ASSERT_EQ(room.new_k.size(), room.measured_k.size());
    double old_ss = 0.0, new_ss = 0.0;
    for (size_t k = 0; k < room.measured_k.size(); ++k) {
      EXPECT_EQ(room.measured_k[k], *data.samples[fit_end + k].room_temperature_k[i]);
      old_ss += std::pow(room.old_k[k] - room.measured_k[k], 2);
      new_ss += std::pow(room.new_k[k] - room.measured_k[k], 2);
    }
    EXPECT_LT(new_ss, old_ss) << room.room_id;
    // At an origin both start from the filter's estimate, near the measurement (0.05 K
    // noise); 24 h later the wrong old model has drifted away.
    EXPECT_NEAR(room.new_k[96], room.measured_k[96], 0.15) << room.room_id;
    EXPECT_NEAR(room.old_k[96], room.measured_k[96], 0.3) << room.room_id;
  }
}

TEST(Identification, MovesAirCapacityTowardsTheTruth) {
  // The dominant time constant of a room is well determined: its error must shrink.
  const HouseConfig prior = ThreeRoomHouse();
  const HouseConfig truth = Perturbed(prior);
  StatusOr<IdentificationResult> r = Identify(prior, Simulate(truth, 6, 0.02, 3), ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  for (int i = 0; i < 3; ++i) {
    const double before = std::abs(std::log(prior.rooms[i].ambient_conductance_w_per_k /
                                            truth.rooms[i].ambient_conductance_w_per_k));
    const double after = std::abs(std::log(r->house.rooms[i].ambient_conductance_w_per_k /
                                           truth.rooms[i].ambient_conductance_w_per_k));
    EXPECT_LT(after, before) << "room " << i;
  }
}

TEST(Identification, RecoversReturnFactorsFromTheHeat) {
  // Section 3.6.6: with the heat measured, a_i comes from eqs. 3.48-3.51.
  const HouseConfig prior = ThreeRoomHouse();
  HouseConfig truth = Perturbed(prior);
  const double a[] = {1.03, 0.96, 1.01};
  for (int i = 0; i < 3; ++i) truth.rooms[i].return_factor = a[i];
  StatusOr<IdentificationResult> r = Identify(prior, Simulate(truth, 6, 0.02, 9), ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r->house.rooms[i].return_factor, a[i], 0.005) << i;
  EXPECT_GT(r->heat_samples, 0);
  EXPECT_LT(r->heat_rms_new_w, 0.2 * r->heat_rms_old_w);
  EXPECT_EQ(r->parameters.back().path, "/rooms/2/return_factor");
}

TEST(Identification, RejectsAFitThatGainsNothing) {
  // The data come from the house itself: the fit cannot improve by 5 %.
  const HouseConfig prior = ThreeRoomHouse();
  StatusOr<IdentificationResult> r = Identify(prior, Simulate(prior, 6, 0.05, 11), ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_FALSE(r->accepted);
  EXPECT_NE(r->reason.find("rejected"), std::string::npos) << r->reason;
}

TEST(Identification, LeavesWhatTheDataCannotSeeAtThePrior) {
  // Without sun the solar gains do not enter the simulation: the prior holds them.
  const HouseConfig prior = ThreeRoomHouse();
  StatusOr<IdentificationResult> r =
      Identify(prior, Simulate(Perturbed(prior), 6, 0.05, 5, /*sun=*/false), ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r->house.rooms[i].solar_gain_w, prior.rooms[i].solar_gain_w,
                1e-6 * prior.rooms[i].solar_gain_w);
  }
}

TEST(Identification, RoomsMissingSometimesAreFine) {
  const HouseConfig prior = ThreeRoomHouse();
  IdentificationData data = Simulate(Perturbed(prior), 6, 0.05, 7);
  for (size_t k = 0; k < data.samples.size(); k += 3) data.samples[k].room_temperature_k[1].reset();
  StatusOr<IdentificationResult> r = Identify(prior, data, ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->accepted) << r->reason;
}

// A routine the RC parameters cannot express: dinner in room 0 from 17 to 18 UTC and
// breakfast at 6, every day.
HouseConfig WithDinner(HouseConfig house) {
  house.rooms[0].daily_gains_w.assign(kDailyGainHours, 0.0);
  house.rooms[0].daily_gains_w[17] = 700.0;
  house.rooms[0].daily_gains_w[6] = 300.0;
  return house;
}

TEST(Identification, LearnsADailyGainsProfileAndPredictsItAhead) {
  const HouseConfig prior = ThreeRoomHouse();
  const IdentificationData data = Simulate(WithDinner(prior), 7, 0.05, 11);
  IdentificationOptions without = ShortOptions();
  IdentificationOptions with = ShortOptions();
  with.fit_daily_gains = true;
  StatusOr<IdentificationResult> a = Identify(prior, data, without);
  StatusOr<IdentificationResult> b = Identify(prior, data, with);
  ASSERT_TRUE(a.ok()) << a.status().message();
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_TRUE(b->accepted) << b->reason;
  // The profile is in the fitted house, with 24 values per room, dinner found where it is.
  ASSERT_EQ(b->house.rooms[0].daily_gains_w.size(), static_cast<size_t>(kDailyGainHours));
  EXPECT_NEAR(b->house.rooms[0].daily_gains_w[17], 700.0, 150.0);
  EXPECT_NEAR(b->house.rooms[0].daily_gains_w[12], 0.0, 150.0);
  EXPECT_TRUE(ValidateHouse(b->house).empty());
  // Room 0 predicts 24 h ahead much better with the profile than the parameters alone can.
  EXPECT_LT(b->rooms[0].new_rms_k[2], 0.5 * a->rooms[0].new_rms_k[2]);
  bool named = false;
  for (const IdentifiedParameter& p : b->parameters) {
    named = named || p.path == "/rooms/0/daily_gains_w/17";
  }
  EXPECT_TRUE(named);
  // Without the option no profile appears.
  EXPECT_TRUE(a->house.rooms[0].daily_gains_w.empty());
}

TEST(Identification, ScalesTheHeatPumpCurveWhereElectricPowerIsReported) {
  // A pump that gives 8 % more heat than eq. 4.18 says for its electric power.
  const HouseConfig prior = ThreeRoomHouse();
  IdentificationData data = Simulate(Perturbed(prior), 6, 0.05, 7);
  const HeatPumpModel curve(prior.heat_pump);
  int reported = 0;
  for (IdentificationSample& s : data.samples) {
    if (!s.heat_pump_on) continue;
    s.electric_w = 400.0 + 100.0 * (reported++ % 7);
    const double cop =
        HeatPumpModel::CarnotCop(s.supply_temperature_k, s.outdoor_temperature_k).value();
    s.heat_w = 1.08 * curve.HeatPowerW(*s.electric_w, cop);
  }
  StatusOr<IdentificationResult> r = Identify(prior, data, ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_GT(r->cop_samples, 100);
  EXPECT_NEAR(r->cop_factor, 1.08, 1e-9);
  EXPECT_LT(r->cop_rms_new_w, 1e-6);
  EXPECT_GT(r->cop_rms_old_w, 10.0);
  // Without electric power: nothing to report.
  StatusOr<IdentificationResult> none =
      Identify(prior, Simulate(prior, 6, 0.05, 7), ShortOptions());
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->cop_samples, 0);
  EXPECT_TRUE(std::isnan(none->cop_factor));
}

void ExpectError(const IdentificationData& data, const std::string& words) {
  StatusOr<IdentificationResult> r = Identify(ThreeRoomHouse(), data, ShortOptions());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find(words), std::string::npos) << r.status().message();
}

TEST(Identification, BadDataGiveClearErrors) {
  const HouseConfig prior = ThreeRoomHouse();
  const IdentificationData good = Simulate(prior, 6, 0.05, 1);

  IdentificationData few = good;
  few.samples.resize(300);
  ExpectError(few, "too few samples");

  IdentificationData nan = good;
  nan.samples[40].outdoor_temperature_k = NAN;
  ExpectError(nan, "sample 40: outdoor temperature is not finite");

  IdentificationData nan_heat = good;
  nan_heat.samples[42].heat_w = NAN;
  ExpectError(nan_heat, "sample 42: heat is not finite");

  IdentificationData nan_room = good;
  nan_room.samples[41].room_temperature_k[2] = NAN;
  ExpectError(nan_room, "sample 41: room 0.3: temperature is not finite");

  IdentificationData missing = good;
  for (IdentificationSample& s : missing.samples) s.room_temperature_k[1].reset();
  ExpectError(missing, "room 0.2 has no measurement");

  IdentificationData constant = good;
  for (IdentificationSample& s : constant.samples) {
    for (auto& t : s.room_temperature_k) t = 294.15;
  }
  ExpectError(constant, "constant");

  IdentificationData gap = good;
  gap.samples.erase(gap.samples.begin() + 100);
  ExpectError(gap, "sample 100: not 900 s after");

  IdentificationData cold = good;
  for (IdentificationSample& s : cold.samples) s.heat_pump_on = false;
  ExpectError(cold, "never heated");

  IdentificationData wrong_rooms = good;
  wrong_rooms.room_ids[0] = "9.9";
  ExpectError(wrong_rooms, "data room 0 is '9.9'");
}

TEST(Identification, OptionsNameTheBrokenField) {
  IdentificationOptions o;
  EXPECT_TRUE(o.Validate().empty());
  o.prior_log_std = 0.0;
  ASSERT_EQ(o.Validate().size(), 1u);
  EXPECT_EQ(o.Validate()[0].path, "prior_log_std");
  o = IdentificationOptions();
  o.max_wall_s = -1.0;
  ASSERT_EQ(o.Validate().size(), 1u);
  EXPECT_EQ(o.Validate()[0].path, "max_wall_s");
  o.max_wall_s = NAN;
  ASSERT_EQ(o.Validate().size(), 1u);
  EXPECT_EQ(o.Validate()[0].path, "max_wall_s");
}

// A cancel (the service's DELETE of a running fit job) ends the fit at the first check
// that sees it, within the Jacobian's simulations, and leaves nothing to store.
TEST(Identification, AStopHookEndsTheFitAtOnceAndKeepsNothing) {
  const HouseConfig prior = ThreeRoomHouse();
  const IdentificationData data = Simulate(Perturbed(prior), 6, 0.05, 7);
  IdentificationOptions o = ShortOptions();
  int calls = 0;
  o.should_stop = [&] {
    ++calls;
    return false;
  };
  StatusOr<IdentificationResult> full = Identify(prior, data, o);
  ASSERT_TRUE(full.ok()) << full.status().message();
  const int full_calls = calls;
  const int full_iterations = full->fit.iterations;
  ASSERT_GE(full_iterations, 3);
  // Asked inside the iterations (the Jacobian, the damping attempts), not only between them.
  EXPECT_GT(full_calls, 3 * full_iterations);

  const int stop_at = full_calls / 3;
  calls = 0;
  o.should_stop = [&] { return ++calls >= stop_at; };
  StatusOr<IdentificationResult> stopped = Identify(prior, data, o);
  ASSERT_FALSE(stopped.ok());
  EXPECT_EQ(stopped.status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(stopped.status().reason(), "cancelled");
  EXPECT_EQ(calls, stop_at) << "the fit went on after the hook said stop";
  int iterations = -1;
  ASSERT_EQ(std::sscanf(stopped.status().message().c_str(), "the fit was cancelled after %d",
                        &iterations),
            1)
      << stopped.status().message();
  EXPECT_LT(iterations, full_iterations);
}

// A fit that runs out of its wall-clock budget keeps its best point, is validated and is
// rejected with the reason; it is never accepted. (A budget of 1 ns is spent before the
// first iteration: no wall-clock assumption beyond that.)
TEST(Identification, AFitOutOfTimeIsValidatedButRejectedWithTheReason) {
  const HouseConfig prior = ThreeRoomHouse();
  IdentificationOptions o = ShortOptions();
  o.max_wall_s = 1e-9;
  StatusOr<IdentificationResult> r = Identify(prior, Simulate(Perturbed(prior), 6, 0.05, 7), o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_FALSE(r->accepted);
  EXPECT_TRUE(r->fit.budget_reached);
  EXPECT_FALSE(r->fit.converged);
  EXPECT_EQ(r->fit.iterations, 0);
  EXPECT_EQ(r->reason.rfind("rejected: time budget of 1e-09 s reached after 0 iterations; mean "
                            "24 h-ahead RMS",
                            0),
            0u)
      << r->reason;
  ASSERT_EQ(r->rooms.size(), 3u);
  for (const RoomPredictionRms& room : r->rooms) EXPECT_TRUE(std::isfinite(room.new_rms_k[2]));
  for (const IdentifiedParameter& p : r->parameters) {
    // (The return factors are a linear fit after the dynamics: they still follow the heat.)
    if (p.path.find("return_factor") != std::string::npos) continue;
    EXPECT_DOUBLE_EQ(p.new_value, p.old_value) << p.path << ": no iteration, no change";
    EXPECT_TRUE(std::isnan(p.std_error)) << p.path << ": no curvature at a point not optimal";
  }
}

}  // namespace
}  // namespace heatmpc
