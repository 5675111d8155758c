#include "core/control/control_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/control/actuation.h"
#include "core/control/excitation_schedule.h"
#include "core/control/grid_limits.h"
#include "core/control/internal/fallback_rule.h"
#include "core/control/internal/flex_problem.h"
#include "core/control/internal/forecast_profile.h"
#include "core/control/planners.h"
#include "core/estimation/multizone_ekf.h"
#include "core/estimation/single_zone_kf.h"
#include "core/model/heat_pump_model.h"
#include "core/signals/tariffs.h"

namespace heatmpc {

// Defined with the MPC adapters (mpc_planners.cc): nullptr when a layer cannot be built.
std::unique_ptr<FlexPlanner> MakeFlexPlanner(const HouseConfig& house);
std::unique_ptr<ComfortPlanner> MakeComfortPlanner(const HouseConfig& house);

namespace {

// A learnt room disturbance this large is worth a homeowner's attention, W.
constexpr double kReportedDisturbanceW = 50.0;

struct InitialLike {
  EstimatorState ekf, kf;
};

// Runs a planner call; an exception becomes an Internal status, so a defect in one solver
// gives this house a fallback setpoint instead of ending the process (and every house).
template <typename Call>
auto Guarded(const char* what, Call&& call) -> decltype(call()) {
  try {
    return call();
  } catch (const std::exception& e) {
    return Internal(std::string(what) + " raised an exception: " + e.what());
  } catch (...) {
    return Internal(std::string(what) + " raised an unknown exception");
  }
}
// The excitation day's comfort guard acts this share of each side of the band before its
// bound: a room 0.25 K below its reference (cold side 0.5 K) is heated whatever the schedule
// says, one 0.75 K above (warm side 1.5 K) is closed. Half the band, because a floor keeps heating
// (or not) for hours after its valve moves: on the plant twin a guard at 0.7 K let rooms overshoot
// the band by up to 1 K.
constexpr double kExcitationGuardMarginShare = 0.5;
// The room check (Replan): shortfalls below this are noise, K; no hour's mean reference is
// raised by more than the other, K (a plan that cannot keep a room in its band then still
// heats it as much as two kelvin of the mean buy, rather than without bound).
// A room whose share of the per-room plan's heat in an hour is below this coasts.
constexpr double kCoastShare = 0.02;
constexpr double kRoomCheckMinLiftK = 0.05;
constexpr double kRoomCheckMaxLiftK = 2.0;
// A gap longer than this between steps resets the estimators instead of predicting blind.
constexpr int64_t kMaxGapS = 7 * 86400;

}  // namespace

struct ControlLoop::Impl {
  HouseConfig house;
  ControlLoopOptions options;
  MultiZoneEkf ekf;
  SingleZoneKf kf;
  std::shared_ptr<const FlexPlanner> flex;
  std::shared_ptr<const ComfortPlanner> comfort;
  int64_t slot_s = 900;
  int64_t hour_s = 3600;
  RuleBasedOptions curve;  // the fallback's heating curve, commissioned for this house

  const MultiZoneModel& model() const { return ekf.model(); }
  int rooms() const { return model().room_count(); }

  MultiZoneInput InputFor(const Setpoints& s, const Measurement& m, int64_t slot) const;
  Disturbance DisturbanceFor(const Measurement& m, const Forecasts& f, int64_t t) const;
  double HeatIntoFloorsW(const Measurement& m, int64_t slot, const EstimatorState& ekf_state,
                         const MultiZoneInput& u) const;
  double MinimumHeatW(const Eigen::VectorXd& temperatures_k, const ControlStepInputs& in,
                      int64_t slot) const;
  void PredictEkfTo(int64_t slot, const ControlStepInputs& in, ControlLoopState* st,
                    std::vector<std::string>* notes) const;
  // Both leave the reason in *plan_failure when the flex MPC gave no plan.
  void RunHourly(int64_t hour, const ControlStepInputs& in, bool stale, ControlLoopState* st,
                 ControlStepResult* out, std::string* plan_failure) const;
  // The flex MPC's plan for the hour starting at hour_start_s, from the KF's estimate.
  void Replan(int64_t hour_start_s, const ControlStepInputs& in, bool stale, ControlLoopState* st,
              ControlStepResult* out, std::string* plan_failure) const;
  // The room check of the upper level's plan (docs/comfort-every-room.md, "The room
  // check"): per hour of the plan, how far the coldest room would fall below its reference
  // - band + margin on the multi-zone model, K (0 where every room stays above).
  std::vector<double> RoomShortfallsK(const BudgetPlan& plan, const FlexMpcInput& req,
                                      const ControlStepInputs& in, const ControlLoopState& st,
                                      int* worst_room) const;
  double MeanReferenceK(const std::vector<double>& references_k) const {
    return model().area_weights().dot(
        Eigen::Map<const Eigen::VectorXd>(references_k.data(), rooms()));
  }
  // The references in force at time t (at or after the slot of in.time_s), house order.
  const std::vector<double>& ReferencesAt(const ControlStepInputs& in, int64_t t) const {
    if (in.reference_trajectory_k.empty()) return in.references_k;
    const int64_t j = (t - FloorToMultiple(in.time_s, slot_s)) / slot_s;
    const int64_t last = static_cast<int64_t>(in.reference_trajectory_k.size()) - 1;
    return in.reference_trajectory_k[std::clamp<int64_t>(j, 0, last)];
  }
  std::vector<double> BestRoomTemperatures(const Measurement& m, const EstimatorState& e) const;
  Setpoints Decide(int64_t slot, const ControlStepInputs& in, bool stale,
                   const ControlLoopState& st, const std::string& plan_failure,
                   std::vector<std::string>* notes) const;
  Setpoints Fallback(int64_t slot, const ControlStepInputs& in, const ControlLoopState& st,
                     const std::vector<double>& references_k, std::string reason) const;
  // The excitation day's setpoint for a slot inside it: the schedule's valves under the
  // comfort guard, the heating curve's supply, the heat pump on while a valve is open.
  Setpoints Excitation(int64_t slot, const ControlStepInputs& in, const ControlLoopState& st,
                       const ExcitationSchedule& day, std::vector<std::string>* notes) const;
  // Never restart inside the minimum off-time, never stop inside the minimum on-time
  // (section 4.3.2), whatever path produced s; then the grid operator's limits, which
  // override both (a lock switches the heat pump off, a cap lowers its supply); then
  // records a switch in st.
  void GuardSwitching(int64_t slot, const ControlStepInputs& in, Setpoints* s, ControlLoopState* st,
                      std::vector<std::string>* notes) const;
  // Whether the plan has the heat pump on in an hour a lock now overlaps, or plans more
  // electric power than a cap now allows, from the hour of `slot` on (limits pushed after
  // it was made).
  bool PlanBreaksGridLimits(const BudgetPlan& plan, const ControlStepInputs& in,
                            int64_t hour) const;
  // The lowest first supply command that does not stop the running compressor, K (0: no
  // such bound): the measured supply less comfort_mpc.max_supply_drop_k while it runs.
  double LowestSupplyWhileRunningK(int64_t slot, const ControlStepInputs& in,
                                   const ControlLoopState& st) const;
  std::vector<RoomEstimate> EstimatesOf(const ControlLoopState& st) const;
  // Each room against its band after the step, and what the setpoints do about it.
  std::vector<RoomStatus> RoomStatuses(int64_t slot, const ControlStepInputs& in, bool fresh,
                                       const ControlLoopState& st, const Setpoints& s) const;
  void Finish(int64_t slot, std::chrono::steady_clock::time_point started, Setpoints s,
              ControlLoopState* next, ControlStepResult* out) const;
};

ControlLoop::ControlLoop(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ControlLoop::~ControlLoop() = default;

StatusOr<std::unique_ptr<ControlLoop>> ControlLoop::Create(const HouseConfig& house,
                                                           const ControlLoopOptions& options,
                                                           ControlLoopPlanners planners) {
  StatusOr<MultiZoneEkf> ekf = MultiZoneEkf::Create(house);
  if (!ekf.ok()) return ekf.status();
  StatusOr<SingleZoneKf> kf = SingleZoneKf::Create(house);
  if (!kf.ok()) return kf.status();
  if (std::llround(house.ekf.sample_time_s) != std::llround(house.comfort_mpc.sample_time_s) ||
      std::llround(house.kf.sample_time_s) != std::llround(house.flex_mpc.sample_time_s)) {
    return InvalidArgument(
        "the EKF must run at the comfort MPC's sample time and the KF at the flex MPC's");
  }
  auto impl = std::unique_ptr<Impl>(new Impl{
      house, options, std::move(ekf).value(), std::move(kf).value(), nullptr, nullptr,
      std::llround(house.comfort_mpc.sample_time_s), std::llround(house.flex_mpc.sample_time_s),
      RuleBasedOptions::CommissionedFor(house)});
  if (impl->hour_s % impl->slot_s != 0) {
    return InvalidArgument("the flex MPC's sample time must be a multiple of the comfort MPC's");
  }
  if (options.use_mpc) {
    impl->flex = planners.flex ? std::move(planners.flex) : MakeFlexPlanner(house);
    impl->comfort = planners.comfort ? std::move(planners.comfort) : MakeComfortPlanner(house);
  }
  return std::unique_ptr<ControlLoop>(new ControlLoop(std::move(impl)));
}

const HouseConfig& ControlLoop::house() const { return impl_->house; }
double ControlLoop::slot_s() const { return static_cast<double>(impl_->slot_s); }
int64_t ControlLoop::SlotStart(int64_t time_s) const {
  return FloorToMultiple(time_s, impl_->slot_s);
}
int ControlLoop::ReferenceTrajectorySlots() const {
  return static_cast<int>(impl_->house.flex_mpc.horizon_steps * (impl_->hour_s / impl_->slot_s) +
                          1);
}

ControlLoopState ControlLoop::InitialState(int64_t time_s) const {
  ControlLoopState s;
  const int64_t slot = SlotStart(time_s);
  s.ekf = impl_->ekf.InitialState(slot);
  s.kf = impl_->kf.InitialState(FloorToMultiple(slot, impl_->hour_s));
  s.last_setpoints.time_s = slot;
  s.last_setpoints.valid_until_s = slot;
  s.last_setpoints.valves_open.assign(impl_->rooms(), false);
  s.last_setpoints.supply_temperature_k =
      KelvinFromCelsius(impl_->house.heat_pump.supply_temperature_min_c);
  s.last_setpoints.source = SetpointSource::kInitial;
  return s;
}

MultiZoneInput ControlLoop::Impl::InputFor(const Setpoints& s, const Measurement& m,
                                           int64_t slot) const {
  // What was applied over the slot that just ended: measured valves and supply temperature
  // when the house reports them, otherwise what we commanded. With the heat pump off the
  // water is not heated, so no heat reaches the floors (q = 0 in eq. 3.17).
  const bool measured_now = m.time_s > slot - slot_s && m.time_s <= slot + slot_s;
  std::vector<bool> open = s.valves_open;
  open.resize(rooms(), false);
  double supply_k = s.supply_temperature_k;
  if (measured_now) {
    for (int i = 0; i < rooms() && i < static_cast<int>(m.valves_open.size()); ++i) {
      if (m.valves_open[i].has_value()) open[i] = *m.valves_open[i];
    }
    if (m.supply_temperature_k) supply_k = *m.supply_temperature_k;
  }
  bool heating = s.heat_pump_on;
  if (measured_now && m.heat_pump_electric_power_w) {
    heating = *m.heat_pump_electric_power_w > house.operation.heat_pump_on_threshold_w;
  }
  MultiZoneInput u{model().FlowsForValves(open), supply_k};
  if (!heating) u.flow_kg_per_s.setZero();
  return u;
}

Disturbance ControlLoop::Impl::DisturbanceFor(const Measurement& m, const Forecasts& f,
                                              int64_t t) const {
  WeatherProfile w = SampleWeather(f, {t}, m.outdoor_temperature_k.value_or(kZeroCelsiusInKelvin));
  double ambient_k = w.ambient_temperature_k.values[0];
  double irradiance = w.solar_irradiance_w_m2.values[0];
  if (m.time_s > t - slot_s && m.time_s <= t + 2 * slot_s) {
    if (m.outdoor_temperature_k) ambient_k = *m.outdoor_temperature_k;
    if (m.solar_irradiance_w_m2) irradiance = *m.solar_irradiance_w_m2;
  }
  return {std::max(0.0, irradiance) / house.solar.irradiance_full_scale_w_m2, ambient_k};
}

double ControlLoop::Impl::HeatIntoFloorsW(const Measurement& m, int64_t slot,
                                          const EstimatorState& ekf_state,
                                          const MultiZoneInput& u) const {
  // The KF's input is the heat the house received over the slot (eq. 7.3). Measured when
  // the house reports supply and return temperatures with the heat pump running:
  // c q_tot (T_s - T_r), q_tot the nominal flows of the open circuits (the true flows are
  // not known; their error scales this heat). Otherwise the model's heat into the floors
  // (eq. 3.17) or, for a house that tracks eq. 3.34, that regression.
  const bool measured_now = m.time_s > slot - slot_s && m.time_s <= slot + slot_s;
  const double flow_kg_per_s = u.flow_kg_per_s.sum();
  if (measured_now && m.supply_temperature_k && m.return_temperature_k &&
      std::isfinite(*m.supply_temperature_k) && std::isfinite(*m.return_temperature_k)) {
    if (flow_kg_per_s <= 0.0) return 0.0;
    return std::max(0.0,
                    HeatPowerFromWaterW(model().water_specific_heat_j_per_kg_k(), flow_kg_per_s,
                                        *m.supply_temperature_k, *m.return_temperature_k));
  }
  const Eigen::VectorXd x = MultiZoneEkf::Temperatures(ekf_state, rooms());
  if (house.comfort_mpc.heat_tracking == HeatTracking::kConsumptionEq334) {
    return std::max(0.0, model().HeatConsumptionW(x, u));
  }
  return std::max(0.0, model().HeatInflowsW(x, u).sum());
}

double ControlLoop::Impl::MinimumHeatW(const Eigen::VectorXd& temperatures_k,
                                       const ControlStepInputs& in, int64_t slot) const {
  // P_h at P_e,min (eqs. 4.18-4.19): below it the compressor cannot modulate and stops at
  // low load (and a real pump then locks out for hours, thesis 4.3). The Carnot COP is
  // taken at the lowest supply temperature that still heats the warmest floor (2 K above
  // it): the COP falls as the supply rises, so this is the largest minimum the chosen
  // supply can have.
  const double ambient_k = DisturbanceFor(in.measurement, in.forecasts, slot).ambient_temperature_k;
  const double supply_k = std::max(KelvinFromCelsius(house.heat_pump.supply_temperature_min_c),
                                   temperatures_k.head(rooms()).maxCoeff() + 2.0);
  StatusOr<double> cop = HeatPumpModel::CarnotCop(supply_k, ambient_k);
  if (!cop.ok()) return 0.0;
  return HeatPumpModel(house.heat_pump).MinHeatPowerW(*cop);
}

void ControlLoop::Impl::PredictEkfTo(int64_t slot, const ControlStepInputs& in,
                                     ControlLoopState* st, std::vector<std::string>* notes) const {
  if (slot - st->ekf.time_s > kMaxGapS || st->ekf.time_s > slot) {
    notes->push_back("estimators restarted: no step for more than 7 days");
    st->ekf = ekf.InitialState(slot);
    st->kf = kf.InitialState(FloorToMultiple(slot, hour_s));
    st->hour_heat_j = st->hour_heat_s = 0.0;
    return;
  }
  int skipped = 0;
  while (st->ekf.time_s < slot) {
    const int64_t from = st->ekf.time_s;
    const MultiZoneInput u = InputFor(st->last_setpoints, in.measurement, from + slot_s);
    const Disturbance d = DisturbanceFor(in.measurement, in.forecasts, from);
    const double heat_w = HeatIntoFloorsW(in.measurement, from + slot_s, st->ekf, u);
    if (!ekf.Predict(u, d, &st->ekf).ok()) {
      notes->push_back("EKF prediction failed; estimator restarted");
      st->ekf = ekf.InitialState(slot);
      return;
    }
    st->hour_heat_j += heat_w * static_cast<double>(slot_s);
    st->hour_heat_s += static_cast<double>(slot_s);
    ++skipped;
  }
  if (skipped > 1) {
    notes->push_back(std::to_string(skipped - 1) + " missed slot(s) predicted without data");
  }
}

std::vector<double> ControlLoop::Impl::BestRoomTemperatures(const Measurement& m,
                                                            const EstimatorState& e) const {
  std::vector<double> t(rooms());
  for (int i = 0; i < rooms(); ++i) {
    t[i] = e.mean(rooms() + i);
    if (i < static_cast<int>(m.room_temperature_k.size()) && m.room_temperature_k[i] &&
        std::isfinite(*m.room_temperature_k[i])) {
      t[i] = *m.room_temperature_k[i];
    }
  }
  return t;
}

void ControlLoop::Impl::RunHourly(int64_t hour, const ControlStepInputs& in, bool stale,
                                  ControlLoopState* st, ControlStepResult* out,
                                  std::string* plan_failure) const {
  // KF (chapter 7): predict over the past hour(s) with the heat actually delivered, then
  // correct with the mean room temperature now (eq. 7.4).
  if (hour - st->kf.time_s > kMaxGapS || st->kf.time_s > hour) st->kf = kf.InitialState(hour);
  const double mean_heat_w = st->hour_heat_s > 0 ? st->hour_heat_j / st->hour_heat_s : 0.0;
  while (st->kf.time_s < hour) {
    const Disturbance d = DisturbanceFor(in.measurement, in.forecasts, st->kf.time_s);
    if (!kf.Predict(mean_heat_w, d, &st->kf).ok()) {
      st->kf = kf.InitialState(hour);
      out->notes.push_back("KF prediction failed; estimator restarted");
    }
  }
  st->hour_heat_j = st->hour_heat_s = 0.0;
  const bool fresh =
      in.measurement.time_s > hour - slot_s && in.measurement.time_s <= hour + hour_s;
  bool any_room = false;
  for (const auto& r : in.measurement.room_temperature_k) any_room = any_room || r.has_value();
  if (fresh && any_room) {
    const std::vector<double> rooms_k = BestRoomTemperatures(in.measurement, st->ekf);
    const double mean_k =
        model().area_weights().dot(Eigen::Map<const Eigen::VectorXd>(rooms_k.data(), rooms()));
    if (!kf.Correct(mean_k, &st->kf).ok()) out->notes.push_back("KF correction skipped");
  }

  st->last_hourly_s = hour;
  Replan(hour, in, stale, st, out, plan_failure);
}

void ControlLoop::Impl::Replan(int64_t hour, const ControlStepInputs& in, bool stale,
                               ControlLoopState* st, ControlStepResult* out,
                               std::string* plan_failure) const {
  out->hourly_ran = true;
  if (!flex) {
    st->plan.reset();
    return;
  }
  if (stale) {
    st->plan.reset();
    return;
  }
  const int horizon = house.flex_mpc.horizon_steps;
  std::vector<int64_t> times(horizon);
  for (int h = 0; h < horizon; ++h) times[h] = hour + h * hour_s;
  FlexPlanRequest request;
  request.hour_start_s = hour;
  FlexMpcInput& req = request.input.flex;
  req.state_k = st->kf.mean.head<2>();
  req.heat_disturbance_w = kf.HeatDisturbanceW(st->kf);
  const WeatherProfile w = SampleWeather(
      in.forecasts, times, in.measurement.outdoor_temperature_k.value_or(kZeroCelsiusInKelvin));
  const bool forecast_prices =
      house.flex_mpc.prices_beyond_published == PriceBeyondPublished::kForecast;
  const Profile prices = forecast_prices ? SamplePricesForecast(in.forecasts, times, hour_s)
                                         : SamplePrices(in.forecasts, times, hour_s);
  const Profile pv = SamplePv(in.forecasts, times, w.solar_irradiance_w_m2.values,
                              house.solar.pv_area_m2, house.solar.pv_efficiency);
  auto note = [&](const char* what, const Profile& p) {
    if (p.extended > 0) {
      out->notes.push_back(std::string(what) + " forecast extended over " +
                           std::to_string(p.extended) + " of " + std::to_string(horizon) +
                           " hours");
    }
  };
  // Inputs the plan has to assume are named with the value assumed.
  if (in.forecasts.weather.empty() && !in.measurement.outdoor_temperature_k) {
    out->notes.push_back("no outdoor temperature known (no sample, no forecast): 0.0 C assumed");
  } else {
    note("weather", w.ambient_temperature_k);
  }
  if (in.forecasts.prices.empty()) {
    char text[96];
    std::snprintf(text, sizeof text, "no price forecast: a flat %.2f DKK/kWh assumed",
                  kFlatPriceDkkPerKwh);
    out->notes.push_back(text);
  } else if (forecast_prices && prices.extended > 0) {
    out->notes.push_back(
        "prices past the published ones forecast (hour of week and recent "
        "level) over " +
        std::to_string(prices.extended) + " of " + std::to_string(horizon) + " hours");
  } else {
    note("price", prices);
  }
  if (!in.forecasts.pv.empty()) note("PV", pv);
  req.ambient_temperature_k = w.ambient_temperature_k.values;
  for (double g : w.solar_irradiance_w_m2.values) {
    req.solar_intensity.push_back(std::max(0.0, g) / house.solar.irradiance_full_scale_w_m2);
  }
  req.price_dkk_per_kwh = prices.values;
  req.pv_power_w = pv.values;
  // Import and export apart (docs/flex-mpc.md): the stored price is the bill's; PV sent to
  // the grid earns the house's export rule on the spot price behind it.
  const TariffConfig& tariffs = in.tariffs ? *in.tariffs : house.forecast_sources.tariffs;
  if (tariffs.export_rule != ExportRule::kNone) {
    for (int h = 0; h < horizon; ++h) {
      req.export_price_dkk_per_kwh.push_back(
          ExportPriceForBillDkkPerKwh(req.price_dkk_per_kwh[h], times[h], tariffs));
    }
  }
  if (!tariffs.Any()) {
    out->notes.push_back(
        "no tariffs in the house file: prices planned as stored, PV sent to the grid earns "
        "nothing");
  }
  const double mean_ref = MeanReferenceK(in.references_k);
  // Eq. 9.15 compares y at the end of hour h with reference_k[h]: the one in force then.
  for (int h = 0; h < horizon; ++h) {
    req.reference_k.push_back(MeanReferenceK(ReferencesAt(in, hour + (h + 1) * hour_s)));
  }
  // The learnt daily gains of all rooms, known ahead like the weather.
  if (house.HasDailyGains()) {
    for (int h = 0; h < horizon; ++h) req.heat_gains_w.push_back(house.TotalDailyGainW(times[h]));
  }
  req.supply_temperature_k = in.measurement.supply_temperature_k.value_or(
      st->last_setpoints.heat_pump_on
          ? st->last_setpoints.supply_temperature_k
          : HeatingCurveSupplyK(curve, house.heat_pump, mean_ref, req.ambient_temperature_k.front(),
                                0.0));
  // Eqs. 9.24-9.25 need how long the heat pump has been in its present state; a switch
  // inside this hour (a replan after a reference change: a negative time in state) decides
  // the leading steps instead (FlexSwitchingHistoryFor).
  const double seconds_in_state_s = st->heat_pump_switched_s
                                        ? static_cast<double>(hour - *st->heat_pump_switched_s)
                                        : std::numeric_limits<double>::infinity();
  const HeatPumpConfig& hp = house.heat_pump;
  const int min_on_steps = SwitchingRuleSteps(hp.min_on_time_s, house.flex_mpc.sample_time_s);
  FlexSwitchingHistory history = FlexSwitchingHistoryFor(
      min_on_steps, SwitchingRuleSteps(hp.min_off_time_s, house.flex_mpc.sample_time_s),
      house.flex_mpc.sample_time_s, st->heat_pump_on, seconds_in_state_s);
  if (!in.grid_limits.empty()) {
    GridLimitSteps limits = GridLimitsForSteps(in.grid_limits, hour, hour_s, horizon);
    if (limits.any()) {
      req.heat_pump_locked = std::move(limits.locked);
      req.electric_power_max_w = std::move(limits.electric_power_max_w);
      // The grid operator ends a run in progress at a lock, whatever its minimum on-time.
      CutSwitchingHistoryAtLock(
          min_on_steps,
          FlexForcedOffSteps(hp, req.heat_pump_locked, req.electric_power_max_w, horizon),
          &history);
    }
  }
  req.heat_pump_on_history = std::move(history.on_history);
  req.heat_pump_on_decided = std::move(history.decided);
  request.options.time_budget_ms = house.flex_mpc.time_budget_ms;
  const bool have_rooms = static_cast<int>(st->ekf.mean.size()) >= 2 * rooms();
  if (ResolvedUpperLayer(house) == UpperLayer::kPerRoom && have_rooms) {
    // The per-room upper layer plans every room on the multi-zone model from the EKF's
    // estimate, with the references in force at the end of each hour.
    RoomPlanInput& per_room = request.input;
    per_room.multizone_state_k = MultiZoneEkf::Temperatures(st->ekf, rooms());
    per_room.room_reference_k.resize(rooms(), horizon);
    for (int h = 0; h < horizon; ++h) {
      const std::vector<double>& refs_k = ReferencesAt(in, hour + (h + 1) * hour_s);
      per_room.room_reference_k.col(h) = Eigen::Map<const Eigen::VectorXd>(refs_k.data(), rooms());
    }
    per_room.room_heat_w = ekf.HeatDisturbanceW(st->ekf);
    if (model().has_daily_gains()) {
      per_room.room_gains_w.resize(rooms(), horizon);
      for (int h = 0; h < horizon; ++h)
        per_room.room_gains_w.col(h) = model().DailyGainsW(times[h]);
    }
  }
  StatusOr<BudgetPlan> plan = Guarded("flex MPC", [&] { return flex->Plan(request); });
  if (!plan.ok()) {
    *plan_failure = "flex MPC failed: " + plan.status().message();
    out->notes.push_back(*plan_failure);
    st->plan.reset();
    return;
  }
  // The flex layer plans the area-weighted mean (eq. 4.10), which a warm room (a kitchen at
  // dinner, a sunny room) can hold up while a leaky one cools for hours. Check the plan room
  // by room on the multi-zone model and, where a room would leave its band, raise the mean's
  // reference by that room's shortfall in those hours and plan once more: the extra heat the
  // plan then buys goes, through the comfort layer's valves, to the rooms below reference.
  if (!plan->note.empty()) out->notes.push_back(plan->note);
  // A per-room plan has every room in it already; the check is for the mean's plan.
  if (house.flex_mpc.room_check && have_rooms && plan->source != "room_plan") {
    int worst_room = -1;
    const std::vector<double> shortfall_k = RoomShortfallsK(*plan, req, in, *st, &worst_room);
    const double max_shortfall_k =
        shortfall_k.empty() ? 0.0 : *std::max_element(shortfall_k.begin(), shortfall_k.end());
    if (max_shortfall_k > kRoomCheckMinLiftK) {
      FlexPlanRequest lifted = request;
      std::vector<double>& lifted_k = lifted.input.flex.reference_k;
      for (size_t h = 0; h < shortfall_k.size() && h < lifted_k.size(); ++h) {
        lifted_k[h] += std::min(shortfall_k[h], kRoomCheckMaxLiftK);
      }
      StatusOr<BudgetPlan> replanned = Guarded("flex MPC", [&] { return flex->Plan(lifted); });
      char text[160];
      if (replanned.ok()) {
        std::snprintf(text, sizeof text,
                      "room check: room %s would fall %.2f K below its band's margin; the "
                      "plan's mean reference raised by up to %.2f K",
                      house.rooms[static_cast<size_t>(worst_room)].id.c_str(), max_shortfall_k,
                      std::min(max_shortfall_k, kRoomCheckMaxLiftK));
        plan = std::move(replanned);
      } else {
        std::snprintf(text, sizeof text, "room check: the raised plan failed (%s); kept the first",
                      replanned.status().message().substr(0, 80).c_str());
      }
      out->notes.push_back(text);
    }
  }
  plan->computed_at_s = std::max(hour, in.time_s);
  plan->mean_reference_k = mean_ref;
  if (plan->source.empty()) plan->source = "flex_mpc";
  st->plan = *plan;
  out->plan = *plan;
}

std::vector<double> ControlLoop::Impl::RoomShortfallsK(const BudgetPlan& plan,
                                                       const FlexMpcInput& req,
                                                       const ControlStepInputs& in,
                                                       const ControlLoopState& st,
                                                       int* worst_room) const {
  const MultiZoneModel& m = model();
  const int n = rooms();
  const int steps_per_hour = static_cast<int>(hour_s / slot_s);
  const double supply_min_k = KelvinFromCelsius(house.heat_pump.supply_temperature_min_c);
  const double supply_max_k = KelvinFromCelsius(house.heat_pump.supply_temperature_max_c);
  // The cold side of the band, less the margin; never above the reference (a margin wider
  // than the cold side would otherwise ask every room to be warmer than its reference).
  const double limit_below_reference_k =
      std::max(0.0, house.comfort.band_cold_k - house.flex_mpc.room_check_margin_k);
  const Eigen::VectorXd k_w_per_k =
      m.water_specific_heat_j_per_kg_k() * m.nominal_flow_kg_per_s().cwiseProduct(m.floor_bias());
  const Eigen::VectorXd disturbance_w = ekf.HeatDisturbanceW(st.ekf);  // zeros if none
  Eigen::VectorXd x = MultiZoneEkf::Temperatures(st.ekf, n);
  std::vector<double> shortfall_k(plan.points.size(), 0.0);
  double worst_k = 0.0;
  for (size_t h = 0; h < plan.points.size() && h < req.ambient_temperature_k.size(); ++h) {
    const Disturbance d{req.solar_intensity[h], req.ambient_temperature_k[h]};
    const int64_t hour_start_s = plan.points[h].time_s;
    const std::vector<double>& refs_k = ReferencesAt(in, hour_start_s + hour_s);
    for (int q = 0; q < steps_per_hour; ++q) {
      // The comfort layer's way of sharing the hour's heat, simplified: the valves of the
      // rooms below reference open (all when none is), at the supply temperature that
      // delivers the planned heat into those floors (eq. 3.17), within the pump's limits.
      MultiZoneInput u;
      u.flow_kg_per_s = Eigen::VectorXd::Zero(n);
      u.supply_temperature_k = supply_min_k;
      const double heat_w = plan.points[h].heat_pump_on ? plan.points[h].heat_power_w : 0.0;
      if (heat_w > 0.0) {
        std::vector<bool> open(n, false);
        bool any = false;
        for (int i = 0; i < n; ++i) {
          open[i] = x(n + i) < refs_k[i];
          any = any || open[i];
        }
        if (!any) open.assign(n, true);
        double k_sum = 0.0, k_floor = 0.0;
        for (int i = 0; i < n; ++i) {
          if (!open[i]) continue;
          u.flow_kg_per_s(i) = m.nominal_flow_kg_per_s()(i);
          k_sum += k_w_per_k(i);
          k_floor += k_w_per_k(i) * x(i);
        }
        u.supply_temperature_k =
            std::clamp((heat_w + k_floor) / std::max(k_sum, 1e-9), supply_min_k, supply_max_k);
      }
      Eigen::VectorXd heat_into_air_w = disturbance_w;
      if (m.has_daily_gains()) heat_into_air_w += m.DailyGainsW(hour_start_s + q * slot_s);
      x = m.Step(x, u, d) + m.g_d() * heat_into_air_w;
    }
    for (int i = 0; i < n; ++i) {
      const double below_k = (refs_k[i] - limit_below_reference_k) - x(n + i);
      if (below_k > shortfall_k[h]) shortfall_k[h] = below_k;
      if (below_k > worst_k) {
        worst_k = below_k;
        *worst_room = i;
      }
    }
  }
  return shortfall_k;
}

double ControlLoop::Impl::LowestSupplyWhileRunningK(int64_t slot, const ControlStepInputs& in,
                                                    const ControlLoopState& st) const {
  // The water is as warm as measured while the compressor runs; commanding it much cooler
  // stops the compressor (max_supply_drop_k).
  const bool running =
      st.heat_pump_on && st.last_setpoints.heat_pump_on &&
      (!in.measurement.heat_pump_electric_power_w ||
       *in.measurement.heat_pump_electric_power_w > house.operation.heat_pump_on_threshold_w);
  const bool fresh_supply = in.measurement.supply_temperature_k &&
                            in.measurement.time_s > slot - slot_s &&
                            in.measurement.time_s <= slot + slot_s;
  if (house.comfort_mpc.max_supply_drop_k > 0.0 && running && fresh_supply) {
    return *in.measurement.supply_temperature_k - house.comfort_mpc.max_supply_drop_k;
  }
  return 0.0;
}

bool ControlLoop::Impl::PlanBreaksGridLimits(const BudgetPlan& plan, const ControlStepInputs& in,
                                             int64_t hour) const {
  if (in.grid_limits.empty()) return false;
  for (const BudgetPoint& p : plan.points) {
    if (p.time_s < hour || !p.heat_pump_on) continue;
    const int64_t end_s = p.time_s + hour_s;
    if (LockOverlapping(in.grid_limits, p.time_s, end_s)) return true;
    const double cap_w =
        ElectricCapOverlapping(in.grid_limits, p.time_s, end_s).electric_power_max_w;
    // Rounding of the plan's own cap: 1 mW.
    if (p.electric_power_w > cap_w + 1e-3 || cap_w < house.heat_pump.electric_power_min_w) {
      return true;
    }
  }
  return false;
}

Setpoints ControlLoop::Impl::Fallback(int64_t slot, const ControlStepInputs& in,
                                      const ControlLoopState& st,
                                      const std::vector<double>& references_k,
                                      std::string reason) const {
  FallbackInputs fi{BestRoomTemperatures(in.measurement, st.ekf), references_k,
                    DisturbanceFor(in.measurement, in.forecasts, slot).ambient_temperature_k};
  const FallbackDecision d = FallbackRule(house, curve, fi);
  Setpoints s;
  s.time_s = slot;
  s.valid_until_s = slot + slot_s;
  s.heat_pump_on = d.heat_demand;
  s.supply_temperature_k = d.supply_temperature_k;
  s.valves_open = d.valves_open;
  s.source = SetpointSource::kFallback;
  s.reason = std::move(reason);
  return s;
}

Setpoints ControlLoop::Impl::Excitation(int64_t slot, const ControlStepInputs& in,
                                        const ControlLoopState& st, const ExcitationSchedule& day,
                                        std::vector<std::string>* notes) const {
  const std::vector<double> rooms_k = BestRoomTemperatures(in.measurement, st.ekf);
  const double band_cold_k = house.comfort.band_cold_k, band_warm_k = house.comfort.band_warm_k;
  const ExcitationGuardResult guard =
      ExcitationComfortGuard(day.ValvesOpen(slot), rooms_k, in.references_k, band_cold_k,
                             band_warm_k, kExcitationGuardMarginShare);
  // The supply the commissioned heating curve gives for the weather and the house's mean
  // error (within the heat pump's supply range): enough for the open rooms, and steady,
  // as the thesis's constant T_out,ref was.
  const FallbackDecision curve_decision =
      FallbackRule(house, curve,
                   {rooms_k, in.references_k,
                    DisturbanceFor(in.measurement, in.forecasts, slot).ambient_temperature_k});
  Setpoints s;
  s.time_s = slot;
  s.valid_until_s = slot + slot_s;
  s.valves_open = guard.valves_open;
  s.supply_temperature_k = curve_decision.supply_temperature_k;
  // Below its minimum output (eqs. 4.18-4.19) the compressor stops at low load and a real
  // pump then locks out for hours: when the guard has closed so many rooms that the open
  // ones cannot take it, the coldest rooms still below the guard's upper bound are opened
  // too (coldest first), as the comfort MPC would; if even that is not enough, the heat pump
  // stays off this slot, unless the guard is heating a cold room: comfort comes first (the
  // comfort MPC relaxes the minimum likewise).
  std::vector<int> topped_up;
  bool below_minimum = false;
  if (house.comfort_mpc.min_heat_while_running && st.ekf.mean.size() >= 2 * rooms()) {
    const Eigen::VectorXd x = MultiZoneEkf::Temperatures(st.ekf, rooms());
    const double min_w = MinimumHeatW(x, in, slot);
    auto heat_w = [&] {
      return model()
          .HeatInflowsW(x, {model().FlowsForValves(s.valves_open), s.supply_temperature_k})
          .sum();
    };
    std::vector<int> candidates;
    for (int i = 0; i < rooms(); ++i) {
      if (!s.valves_open[i] &&
          rooms_k[i] - in.references_k[i] < band_warm_k * (1.0 - kExcitationGuardMarginShare)) {
        candidates.push_back(i);
      }
    }
    std::sort(candidates.begin(), candidates.end(), [&](int a, int b) {
      return rooms_k[a] - in.references_k[a] < rooms_k[b] - in.references_k[b];
    });
    double w = heat_w();
    for (size_t k = 0; k < candidates.size() && w < min_w; ++k) {
      s.valves_open[candidates[k]] = true;
      topped_up.push_back(candidates[k]);
      w = heat_w();
    }
    bool heating_a_cold_room = false;
    for (int i = 0; i < rooms(); ++i) {
      heating_a_cold_room =
          heating_a_cold_room ||
          (s.valves_open[i] &&
           rooms_k[i] - in.references_k[i] <= -band_cold_k * (1.0 - kExcitationGuardMarginShare));
    }
    below_minimum = w < min_w && !heating_a_cold_room;
  }
  s.heat_pump_on = !below_minimum && std::any_of(s.valves_open.begin(), s.valves_open.end(),
                                                 [](bool v) { return v; });
  if (!s.heat_pump_on) {
    s.valves_open.assign(rooms(), false);
    s.supply_temperature_k = KelvinFromCelsius(house.heat_pump.supply_temperature_min_c);
  }
  s.source = SetpointSource::kExcitation;
  const int j = day.SlotIndex(slot);
  std::string note =
      "excitation day: slot " + std::to_string(j + 1) + " of " + std::to_string(day.slots());
  auto list = [&](const char* what, const std::vector<int>& ids) {
    if (ids.empty()) return;
    note += std::string("; ") + what;
    for (size_t k = 0; k < ids.size(); ++k) note += (k ? ", " : " ") + house.rooms[ids[k]].id;
  };
  list("comfort guard heats (near the band's lower bound):", guard.forced_open);
  list("comfort guard closes (near the band's upper bound):", guard.forced_closed);
  list("opened too so the heat pump can run at its minimum output:", topped_up);
  if (below_minimum) note += "; the open rooms cannot take the heat pump's minimum output: off";
  notes->push_back(note);
  return s;
}

Setpoints ControlLoop::Impl::Decide(int64_t slot, const ControlStepInputs& in, bool stale,
                                    const ControlLoopState& st, const std::string& plan_failure,
                                    std::vector<std::string>* notes) const {
  if (stale) {
    std::vector<double> frost(rooms(), KelvinFromCelsius(house.operation.frost_reference_c));
    Setpoints s = Fallback(slot, in, st, frost,
                           st.last_measurement_s == 0
                               ? "no room measurement received yet: frost-safe heating"
                               : "no room measurement since " + FormatTime(st.last_measurement_s) +
                                     ": frost-safe heating");
    s.stale = true;
    return s;
  }
  // The excitation day replaces both MPC layers' choice (the plan's economics included):
  // it needs the heat pump when its rooms are open, whatever the prices.
  if (in.excitation_start_s) {
    const ExcitationSchedule day(house.id, rooms(), *in.excitation_start_s, slot_s);
    if (day.Active(slot)) return Excitation(slot, in, st, day, notes);
  }
  if (!flex || !comfort) {
    return Fallback(slot, in, st, in.references_k,
                    "the MPC layers could not be built for this house");
  }
  const BudgetPoint* now = st.plan ? st.plan->PointAt(slot) : nullptr;
  if (now == nullptr) {
    return Fallback(slot, in, st, in.references_k,
                    plan_failure.empty() ? "no flex plan covers this hour" : plan_failure);
  }
  if (!now->heat_pump_on) {
    Setpoints s;
    s.time_s = slot;
    s.valid_until_s = slot + slot_s;
    s.heat_pump_on = false;
    s.supply_temperature_k = KelvinFromCelsius(house.heat_pump.supply_temperature_min_c);
    s.valves_open.assign(rooms(), false);
    s.source = SetpointSource::kFlexOff;
    return s;
  }
  const int steps = house.comfort_mpc.horizon_steps;
  ComfortMpcInputs req;
  req.state_k = MultiZoneEkf::Temperatures(st.ekf, rooms());
  if (ekf.disturbance_count() > 0) req.room_heat_w = ekf.HeatDisturbanceW(st.ekf);
  if (house.comfort_mpc.min_heat_while_running) {
    req.min_heat_w = MinimumHeatW(req.state_k, in, slot);
  }
  req.min_first_supply_k = LowestSupplyWhileRunningK(slot, in, st);
  std::vector<int64_t> times(steps);
  for (int j = 0; j < steps; ++j) times[j] = slot + j * slot_s;
  const WeatherProfile w = SampleWeather(
      in.forecasts, times, in.measurement.outdoor_temperature_k.value_or(kZeroCelsiusInKelvin));
  const std::vector<double>& ambient_k = w.ambient_temperature_k.values;
  for (int j = 0; j < steps; ++j) {
    req.forecast.push_back({std::max(0.0, w.solar_irradiance_w_m2.values[static_cast<size_t>(j)]) /
                                house.solar.irradiance_full_scale_w_m2,
                            ambient_k[static_cast<size_t>(j)]});
  }
  // The learnt daily gains per room, known ahead like the weather: one column per step.
  if (model().has_daily_gains()) {
    req.room_heat_per_step_w.resize(rooms(), steps);
    for (int j = 0; j < steps; ++j) req.room_heat_per_step_w.col(j) = model().DailyGainsW(times[j]);
  }
  // Figure 10.1: each quarter-hour of the comfort horizon follows the plan's P_h for the
  // hour it lies in. The comfort MPC compares the heat delivered during quarter l (which,
  // with the input held, depends on the state at its start) with the budget for that same
  // quarter, so no extra offset is needed here (docs/comfort-mpc.md, "Timing").
  std::vector<double> budgets_w;
  for (int j = 0; j < steps; ++j) {
    const BudgetPoint* p = st.plan->PointAt(slot + j * slot_s);
    double budget_w = p ? p->heat_power_w : 0.0;
    if (!in.grid_limits.empty()) {
      // Under a cap, no more heat than the pump gives at it with the supply at its maximum:
      // the plan's heat assumes the Carnot COP of the supply when it was made (eq. 9.19),
      // and a budget the cap cannot deliver would only drive the supply up for the cap to
      // cut it down again (ApplyGridLimits).
      const int64_t t = slot + j * slot_s;
      budget_w = std::min(
          budget_w, HeatUnderElectricCapW(
                        house.heat_pump,
                        ElectricCapOverlapping(in.grid_limits, t, t + slot_s).electric_power_max_w,
                        ambient_k[static_cast<size_t>(j)]));
    }
    budgets_w.push_back(budget_w);
  }
  req.heat_budget_w = Eigen::Map<const Eigen::VectorXd>(budgets_w.data(), steps);
  req.room_reference_k = Eigen::Map<const Eigen::VectorXd>(in.references_k.data(), rooms());
  if (!in.reference_trajectory_k.empty()) {
    // Step j's room errors are those of the state at its end (eq. 8.56).
    req.room_reference_per_step_k.resize(rooms(), steps);
    for (int j = 0; j < steps; ++j) {
      const std::vector<double>& refs_k = ReferencesAt(in, times[j] + slot_s);
      req.room_reference_per_step_k.col(j) =
          Eigen::Map<const Eigen::VectorXd>(refs_k.data(), rooms());
    }
  }
  ComfortMpcOptions options;
  options.time_budget_ms = house.comfort_mpc.time_budget_ms;
  RestrictToProfile(house, DisturbanceFor(in.measurement, in.forecasts, slot).ambient_temperature_k,
                    &req);
  // A valve that does not follow its command is planned as it is (core/control/following.h).
  for (const std::optional<bool>& v : ValveOverrides(house, st.following)) {
    req.valve_fixed.push_back(v ? (*v ? 1 : 0) : -1);
  }
  // The per-room plan says which floors take this hour's heat. A room it gives none (less
  // than kCoastShare of the hour's) coasts on its slab: its valve stays closed, so the
  // compressor's least output goes where the plan put it rather than into a slow floor that
  // would be warm hours later (docs/per-room-plan.md). A room already half way to its cold
  // bound is left to the comfort layer whatever the plan said.
  if (now->room_heat_power_w.size() == static_cast<size_t>(rooms())) {
    double total_w = 0.0;
    for (double q : now->room_heat_power_w) total_w += q;
    if (req.valve_fixed.empty()) req.valve_fixed.assign(static_cast<size_t>(rooms()), -1);
    const std::vector<double> rooms_k = BestRoomTemperatures(in.measurement, st.ekf);
    for (int i = 0; i < rooms(); ++i) {
      const bool cooling =
          rooms_k[static_cast<size_t>(i)] <
          in.references_k[static_cast<size_t>(i)] - 0.5 * house.comfort.band_cold_k;
      if (req.valve_fixed[static_cast<size_t>(i)] == -1 && !cooling &&
          now->room_heat_power_w[static_cast<size_t>(i)] < kCoastShare * total_w) {
        req.valve_fixed[static_cast<size_t>(i)] = 0;
      }
    }
  }
  StatusOr<ComfortDecision> decision =
      Guarded("comfort MPC", [&] { return comfort->Decide(req, options); });
  if (!decision.ok()) {
    return Fallback(slot, in, st, in.references_k,
                    "comfort MPC failed: " + decision.status().message());
  }
  Setpoints s;
  s.time_s = slot;
  s.valid_until_s = slot + slot_s;
  s.heat_pump_on = true;
  s.supply_temperature_k = decision->supply_temperature_k.front();
  s.valves_open = decision->valves_open;
  s.source = SetpointSource::kComfortMpc;
  s.solve_time_ms = decision->solve_time_ms;
  if (decision->outcome != SolveOutcome::kOptimal) {
    notes->push_back(std::string("comfort MPC: ") + SolveOutcomeMessage(decision->outcome));
  }
  if (!decision->violated.empty()) notes->push_back("comfort MPC violated: " + decision->violated);
  if (decision->min_heat_relaxed) {
    notes->push_back("no valve set takes the heat pump's minimum output: it may stop at low load");
  }
  return s;
}

StatusOr<ControlStepResult> ControlLoop::Step(const ControlStepInputs& in,
                                              ControlLoopState* st) const {
  const Impl& m = *impl_;
  const auto started = std::chrono::steady_clock::now();
  const int n = m.rooms();
  const int64_t slot = SlotStart(in.time_s);
  if (st->last_step_s != 0 && slot <= st->last_step_s) {
    return FailedPrecondition("the step for this slot has already run");
  }
  if (static_cast<int>(in.references_k.size()) != n) {
    return InvalidArgument("one reference per room is required");
  }
  for (double r : in.references_k) {
    if (!std::isfinite(r)) return InvalidArgument("references must be finite");
  }
  for (const std::vector<double>& entry : in.reference_trajectory_k) {
    if (static_cast<int>(entry.size()) != n ||
        !std::all_of(entry.begin(), entry.end(), [](double r) { return std::isfinite(r); })) {
      return InvalidArgument("every reference trajectory entry needs one finite value per room");
    }
  }
  if (!in.measurement.room_temperature_k.empty() &&
      static_cast<int>(in.measurement.room_temperature_k.size()) != n) {
    return InvalidArgument("measurement must have one room entry per room");
  }
  for (size_t i = 0; i < in.grid_limits.size(); ++i) {
    const GridLimitInterval& g = in.grid_limits[i];
    if (g.to_s <= g.from_s || (!g.lock && !(g.electric_power_max_w >= 0.0))) {
      return InvalidArgument("grid_limits/" + std::to_string(i) +
                             ": needs to_s after from_s and, for a cap, electric_power_max_w >= 0");
    }
  }
  ControlStepResult out;
  ControlLoopState next = *st;
  if (m.ekf.Upgrade(&next.ekf) | m.kf.Upgrade(&next.kf)) {
    out.notes.push_back("estimators extended with heat disturbances (zero to start)");
  }

  m.PredictEkfTo(slot, in, &next, &out.notes);
  const bool fresh =
      in.measurement.time_s > slot - m.slot_s && in.measurement.time_s <= slot + m.slot_s;
  if (fresh && !in.measurement.room_temperature_k.empty()) {
    RoomTemperatureMeasurement y{Eigen::VectorXd::Zero(n), std::vector<bool>(n, false)};
    for (int i = 0; i < n; ++i) {
      if (in.measurement.room_temperature_k[i]) {
        y.temperature_k(i) = *in.measurement.room_temperature_k[i];
        y.present[i] = true;
      }
    }
    Status s = m.ekf.Correct(y, &next.ekf);
    if (!s.ok()) {
      out.notes.push_back("EKF correction skipped: " + s.message());
    } else if (std::count(y.present.begin(), y.present.end(), true) > 0) {
      next.last_measurement_s = std::max(next.last_measurement_s, in.measurement.time_s);
    }
  }
  // Judge the commands in force over the slot just ended against what the house reports.
  if (fresh) UpdateFollowing(m.house, next.last_setpoints, in.measurement, &next.following);
  out.following = next.following;
  const bool stale =
      next.last_measurement_s == 0 ||
      static_cast<double>(slot - next.last_measurement_s) > m.house.operation.stale_after_s;

  const int64_t hour = FloorToMultiple(slot, m.hour_s);
  std::string plan_failure;
  if (hour > next.last_hourly_s) {
    m.RunHourly(hour, in, stale, &next, &out, &plan_failure);
  } else if (next.plan &&
             std::abs(m.MeanReferenceK(in.references_k) - next.plan->mean_reference_k) > 1e-6) {
    // A reference change is answered within the slot, not at the next hour: the plan
    // was made for the old references.
    out.notes.push_back("references changed: flex plan recomputed");
    m.Replan(hour, in, stale, &next, &out, &plan_failure);
  } else if (next.plan && m.PlanBreaksGridLimits(*next.plan, in, hour)) {
    out.notes.push_back("grid limits changed: flex plan recomputed");
    m.Replan(hour, in, stale, &next, &out, &plan_failure);
  }

  Setpoints s = m.Decide(slot, in, stale, next, plan_failure, &out.notes);

  m.GuardSwitching(slot, in, &s, &next, &out.notes);
  out.rooms = m.RoomStatuses(slot, in, fresh, next, s);
  s.actuation = TranslateSetpoints(
      m.house, s, m.DisturbanceFor(in.measurement, in.forecasts, slot).ambient_temperature_k,
      in.references_k);
  m.Finish(slot, started, std::move(s), &next, &out);
  *st = std::move(next);
  return out;
}

std::vector<RoomStatus> ControlLoop::Impl::RoomStatuses(int64_t slot, const ControlStepInputs& in,
                                                        bool fresh, const ControlLoopState& st,
                                                        const Setpoints& s) const {
  const int n = rooms();
  const double band_cold_k = house.comfort.band_cold_k, band_warm_k = house.comfort.band_warm_k;
  // When the plan next has the heat pump on, for "off until" reasons.
  std::optional<int64_t> next_on_s;
  if (st.plan) {
    for (const BudgetPoint& p : st.plan->points) {
      if (p.time_s > slot && p.heat_pump_on) {
        next_on_s = p.time_s;
        break;
      }
    }
  }
  const Eigen::VectorXd disturbance_w = ekf.HeatDisturbanceW(st.ekf);  // zeros if not estimated
  const std::optional<int64_t> lock_until_s = LockOverlapping(in.grid_limits, slot, slot + slot_s);
  std::vector<RoomStatus> out(n);
  for (int i = 0; i < n; ++i) {
    RoomStatus& r = out[i];
    const std::optional<double>& measured =
        i < static_cast<int>(in.measurement.room_temperature_k.size())
            ? in.measurement.room_temperature_k[i]
            : std::nullopt;
    r.measured = fresh && measured.has_value();
    if (r.measured) {
      r.temperature_k = *measured;
    } else if (st.ekf.mean.size() >= 2 * n) {
      r.temperature_k = st.ekf.mean(n + i);
    } else {
      continue;  // kUnknown
    }
    r.deviation_k = r.temperature_k - in.references_k[i];
    r.comfort = r.deviation_k < -band_cold_k  ? RoomComfort::kCold
                : r.deviation_k > band_warm_k ? RoomComfort::kWarm
                                              : RoomComfort::kOk;
    if (r.comfort == RoomComfort::kOk) continue;
    const bool open = i < static_cast<int>(s.valves_open.size()) && s.valves_open[i];
    if (lock_until_s && r.comfort == RoomComfort::kCold) {
      r.reason = "grid lock until " + DanishClockTime(*lock_until_s) + ": the heat pump is off";
      r.until_s = lock_until_s;
    } else if (s.stale) {
      r.reason = s.reason;
    } else if (s.source == SetpointSource::kFallback) {
      r.reason = "fallback setpoint (" + s.reason + ")";
      // The minimum off-time ends at a known time.
      if (!s.heat_pump_on && st.heat_pump_switched_s && !st.heat_pump_on) {
        const int64_t allowed_s =
            *st.heat_pump_switched_s + std::llround(house.heat_pump.min_off_time_s);
        if (allowed_s > slot) r.until_s = allowed_s;
      }
    } else if (s.source == SetpointSource::kExcitation) {
      r.reason = r.comfort == RoomComfort::kCold
                     ? (open ? "excitation day: heated by the comfort guard"
                             : "excitation day: its valve is closed this quarter-hour")
                     : (open ? "excitation day: its valve is open this quarter-hour"
                             : "excitation day: closed by the comfort guard");
    } else if (r.comfort == RoomComfort::kWarm) {
      r.reason = open ? "its valve is open: the heat the plan buys goes to the floors now"
                      : "its valve is closed; the room is warmed by sun, people or its floor";
    } else if (!s.heat_pump_on) {
      if (s.source == SetpointSource::kFlexOff) {
        r.reason = "the plan keeps the heat pump off this hour" +
                   (next_on_s ? " (it runs again from " + FormatTime(*next_on_s) + ")"
                              : std::string(" and the next ones"));
        r.until_s = next_on_s;
      } else {
        r.reason = "the heat pump is off";
      }
    } else if (!open) {
      r.reason =
          "the heat pump runs but its valve is closed this quarter-hour: the comfort MPC "
          "gives the planned heat to other rooms";
    } else {
      r.reason = "heating: its valve is open";
    }
    // What the estimator has learnt about this room (offset-free estimation): a room that
    // persistently gets less heat than its model, or more, is told so with the amount.
    if (std::abs(disturbance_w(i)) >= kReportedDisturbanceW) {
      char text[128];
      std::snprintf(text, sizeof text, "; it gets about %.0f W %s than its model expects",
                    std::abs(disturbance_w(i)), disturbance_w(i) < 0.0 ? "less heat" : "more heat");
      r.reason += text;
    }
  }
  return out;
}

void ControlLoop::Impl::GuardSwitching(int64_t slot, const ControlStepInputs& in, Setpoints* s,
                                       ControlLoopState* st,
                                       std::vector<std::string>* notes) const {
  // The flex MPC plans with these rules (eqs. 9.24-9.25); this guards every other path.
  const int n = rooms();
  const HeatPumpConfig& hp = house.heat_pump;
  const double since_switch_s = st->heat_pump_switched_s
                                    ? static_cast<double>(slot - *st->heat_pump_switched_s)
                                    : std::numeric_limits<double>::infinity();
  if (s->heat_pump_on && !st->heat_pump_on && since_switch_s < hp.min_off_time_s) {
    const int64_t allowed = *st->heat_pump_switched_s + std::llround(hp.min_off_time_s);
    s->heat_pump_on = false;
    s->valves_open.assign(n, false);
    s->source = SetpointSource::kFallback;
    s->reason = "minimum off-time: the heat pump may restart at " + FormatTime(allowed);
  } else if (!s->heat_pump_on && st->heat_pump_on && since_switch_s < hp.min_on_time_s &&
             !s->stale && !LockOverlapping(in.grid_limits, slot, slot + slot_s)) {
    notes->push_back("minimum on-time: heat pump kept on");
    Setpoints keep = Fallback(slot, in, *st, in.references_k, "minimum on-time");
    s->heat_pump_on = true;
    s->supply_temperature_k = keep.supply_temperature_k;
    if (std::none_of(s->valves_open.begin(), s->valves_open.end(), [](bool v) { return v; })) {
      s->valves_open = keep.valves_open;
      if (std::none_of(s->valves_open.begin(), s->valves_open.end(), [](bool v) { return v; })) {
        s->valves_open.assign(n, true);  // somewhere for the heat to go
      }
    }
  }
  if (!in.grid_limits.empty()) {
    // For a cap: the heat open circuits take at a supply temperature, on the EKF's floors
    // (eq. 3.17); the running compressor's supply rule; the warmest rooms close first.
    const Eigen::VectorXd x = MultiZoneEkf::Temperatures(st->ekf, n);
    GridCapContext cap;
    cap.ambient_k = DisturbanceFor(in.measurement, in.forecasts, slot).ambient_temperature_k;
    cap.heat_w = [&](const std::vector<bool>& open, double supply_k) {
      return model().HeatInflowsW(x, {model().FlowsForValves(open), supply_k}).sum();
    };
    cap.lowest_supply_k = LowestSupplyWhileRunningK(slot, in, *st);
    const std::vector<double> rooms_k = BestRoomTemperatures(in.measurement, st->ekf);
    std::vector<double> above_k(n, 0.0);  // a fail-safe step may have no references
    for (int i = 0; i < n && i < static_cast<int>(in.references_k.size()); ++i) {
      above_k[i] = rooms_k[i] - in.references_k[i];
    }
    for (int i = 0; i < n; ++i) cap.closable_rooms.push_back(i);
    std::stable_sort(cap.closable_rooms.begin(), cap.closable_rooms.end(),
                     [&](int a, int b) { return above_k[a] > above_k[b]; });
    const std::string note = ApplyGridLimits(house, in.grid_limits, slot, slot + slot_s, cap, s);
    if (!note.empty()) notes->push_back(note);
  }
  if (s->heat_pump_on != st->heat_pump_on) {
    st->heat_pump_on = s->heat_pump_on;
    st->heat_pump_switched_s = slot;
  }
}

void ControlLoop::Impl::Finish(int64_t slot, std::chrono::steady_clock::time_point started,
                               Setpoints s, ControlLoopState* next, ControlStepResult* out) const {
  if (const BudgetPoint* p = next->plan ? next->plan->PointAt(slot) : nullptr) {
    s.planned_heat_power_w = p->heat_power_w;
  }
  // The solvers' share: the comfort MPC's time (set by Decide) and a plan made in this step.
  if (out->plan) s.solve_time_ms += out->plan->solve_time_ms;
  out->step_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  next->last_setpoints = s;
  next->last_step_s = slot;
  out->setpoints = std::move(s);
  out->estimates = EstimatesOf(*next);
  if (next->ekf.mean.size() >= 2 * rooms()) {
    const Eigen::VectorXd x = MultiZoneEkf::Temperatures(next->ekf, rooms());
    out->mean_room_temperature_k = model().MeanRoomTemperatureK(x);
    out->mean_floor_temperature_k = model().MeanFloorTemperatureK(x);
  }
}

StatusOr<ControlStepResult> ControlLoop::FailSafeStep(const ControlStepInputs& in,
                                                      ControlLoopState* st,
                                                      const std::string& reason) const {
  const Impl& m = *impl_;
  const auto started = std::chrono::steady_clock::now();
  const int64_t slot = SlotStart(in.time_s);
  if (st->last_step_s != 0 && slot <= st->last_step_s) {
    return FailedPrecondition("the step for this slot has already run");
  }
  // Only arithmetic on what arrived: room thermostats against the references (the frost
  // reference when they are unusable) and the heating curve.
  std::vector<double> references_k = in.references_k;
  const bool usable = static_cast<int>(references_k.size()) == m.rooms() &&
                      std::all_of(references_k.begin(), references_k.end(),
                                  [](double r) { return std::isfinite(r); });
  if (!usable)
    references_k.assign(m.rooms(), KelvinFromCelsius(m.house.operation.frost_reference_c));
  ControlStepInputs safe = in;
  safe.measurement.room_temperature_k.resize(m.rooms());
  safe.measurement.valves_open.resize(m.rooms());
  ControlStepResult out;
  ControlLoopState next = *st;
  m.ekf.Upgrade(&next.ekf);
  m.kf.Upgrade(&next.kf);
  Setpoints s = m.Fallback(slot, safe, next, references_k, "control step failed: " + reason);
  out.notes.push_back("control step failed, fail-safe setpoint issued: " + reason);
  m.GuardSwitching(slot, safe, &s, &next, &out.notes);
  if (usable) {
    const bool fresh =
        in.measurement.time_s > slot - m.slot_s && in.measurement.time_s <= slot + m.slot_s;
    out.rooms = m.RoomStatuses(slot, safe, fresh, next, s);
  }
  s.actuation = TranslateSetpoints(
      m.house, s, m.DisturbanceFor(safe.measurement, safe.forecasts, slot).ambient_temperature_k,
      references_k);
  m.Finish(slot, started, std::move(s), &next, &out);
  *st = std::move(next);
  return out;
}

bool ControlLoop::Fits(const ControlLoopState& stored) const {
  // A state stored before the estimators learnt disturbances fits once extended.
  ControlLoopState st = stored;
  impl_->ekf.Upgrade(&st.ekf);
  impl_->kf.Upgrade(&st.kf);
  const InitialLike fresh = {impl_->ekf.InitialState(0), impl_->kf.InitialState(0)};
  return st.ekf.mean.size() == fresh.ekf.mean.size() &&
         st.ekf.covariance.rows() == fresh.ekf.covariance.rows() &&
         st.kf.mean.size() == fresh.kf.mean.size() &&
         st.kf.covariance.rows() == fresh.kf.covariance.rows();
}

std::vector<RoomEstimate> ControlLoop::Estimates(const ControlLoopState& st) const {
  return impl_->EstimatesOf(st);
}

std::vector<RoomEstimate> ControlLoop::Impl::EstimatesOf(const ControlLoopState& st) const {
  const int n = rooms();
  std::vector<RoomEstimate> out(n);
  if (st.ekf.mean.size() < 2 * n) return out;
  const Eigen::VectorXd w = ekf.HeatDisturbanceW(st.ekf);
  for (int i = 0; i < n; ++i) {
    out[i].heat_disturbance_w = w(i);
    out[i].temperature_k = st.ekf.mean(n + i);
    out[i].floor_temperature_k = st.ekf.mean(i);
    out[i].temperature_std_k = std::sqrt(std::max(0.0, st.ekf.covariance(n + i, n + i)));
  }
  return out;
}

}  // namespace heatmpc
