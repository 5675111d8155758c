// Adapters from the concrete MPCs to the planner interfaces ControlLoop uses.
#include <algorithm>
#include <cmath>
#include <memory>

#include "core/control/comfort_mpc.h"
#include "core/control/flex_mpc.h"
#include "core/control/internal/flex_problem.h"
#include "core/control/planners.h"
#include "core/control/room_plan_mpc.h"
#include "core/house/house.h"

namespace heatmpc {
namespace {

// The flex MPC's input for a request (the single-zone fields, the switching history
// from how long the heat pump has been in its state, the grid limits).
FlexMpcInput FlexInputFor(const HouseConfig& house, const FlexRequest& r) {
  FlexMpcInput in;
  in.state_k = r.single_zone_state_k;
  in.ambient_temperature_k = r.ambient_temperature_k;
  in.solar_intensity = r.solar_intensity;
  in.price_dkk_per_kwh = r.price_dkk_per_kwh;
  in.pv_power_w = r.pv_power_w;
  in.reference_k = r.mean_reference_k;
  in.heat_disturbance_w = r.heat_disturbance_w;
  if (house.HasDailyGains()) {
    const auto hour_s = static_cast<int64_t>(std::llround(house.flex_mpc.sample_time_s));
    for (size_t j = 0; j < r.ambient_temperature_k.size(); ++j) {
      in.heat_gains_w.push_back(
          house.TotalDailyGainW(r.hour_start_s + static_cast<int64_t>(j) * hour_s));
    }
  }
  in.supply_temperature_k = r.supply_temperature_k;
  // eqs. 9.24-9.25 need how long the heat pump has been in its present state; a switch
  // inside the first hour (a replan within the hour) decides the leading steps instead.
  const double step_s = house.flex_mpc.sample_time_s;
  const HeatPumpConfig& hp = house.heat_pump;
  const int min_on_steps = SwitchingRuleSteps(hp.min_on_time_s, step_s);
  FlexSwitchingHistory history =
      FlexSwitchingHistoryFor(min_on_steps, SwitchingRuleSteps(hp.min_off_time_s, step_s), step_s,
                              r.heat_pump_on, r.seconds_in_state_s);
  in.heat_pump_locked = r.heat_pump_locked;
  in.electric_power_max_w = r.electric_power_max_w;
  if (!in.heat_pump_locked.empty() || !in.electric_power_max_w.empty()) {
    // The grid operator ends a run in progress at a lock, whatever its minimum on-time.
    CutSwitchingHistoryAtLock(min_on_steps,
                              FlexForcedOffSteps(hp, in.heat_pump_locked, in.electric_power_max_w,
                                                 static_cast<int>(r.ambient_temperature_k.size())),
                              &history);
  }
  in.heat_pump_on_history = history.on_history;
  in.heat_pump_on_decided = history.decided;
  return in;
}

// A plan for the API and the comfort layer from the MPC's hours.
BudgetPlan PlanFromResult(const FlexMpcResult& result, int64_t hour_start_s, double step_s) {
  BudgetPlan plan;
  plan.time_step_s = step_s;
  plan.energy_cost_dkk = result.energy_cost_dkk;
  plan.tracking_cost_dkk = result.tracking_cost_dkk;
  plan.baseline_energy_kwh = result.baseline_energy_kwh;
  plan.baseline_cost_dkk = result.baseline_cost_dkk;
  plan.outcome = result.outcome;
  plan.solve_time_ms = result.solve_time_ms;
  for (size_t j = 0; j < result.hours.size(); ++j) {
    const FlexHourPlan& h = result.hours[j];
    BudgetPoint p;
    p.time_s = hour_start_s + static_cast<int64_t>(j) * std::llround(step_s);
    p.heat_power_w = h.heat_power_w;
    p.electric_power_w = h.electric_power_w;
    p.grid_power_w = h.grid_power_w;
    p.pv_power_w = h.pv_used_w;
    p.heat_pump_on = h.heat_pump_on;
    p.price_dkk_per_kwh = h.price_dkk_per_kwh;
    p.mean_room_temperature_k = h.mean_room_temperature_k;  // at the end of the hour
    p.mean_floor_temperature_k = h.floor_temperature_k;
    plan.points.push_back(p);
  }
  return plan;
}

class FlexMpcPlanner : public FlexPlanner {
 public:
  explicit FlexMpcPlanner(FlexMpc mpc) : mpc_(std::move(mpc)) {}

  StatusOr<BudgetPlan> Plan(const FlexRequest& r) const override {
    FlexMpcInput in = FlexInputFor(mpc_.house(), r);
    FlexMpcSolveOptions options;
    options.time_budget_ms = r.time_budget_ms;
    StatusOr<FlexMpcResult> result = mpc_.Solve(in, options);
    if (!result.ok()) return result.status();

    BudgetPlan plan = PlanFromResult(*result, r.hour_start_s, mpc_.house().flex_mpc.sample_time_s);
    plan.source = "flex_mpc";
    return plan;
  }

 private:
  FlexMpc mpc_;
};

// The per-room upper layer (room_plan_mpc.h) with the single-zone flex MPC behind it: a
// request without the multi-zone state (no EKF estimate yet), or a per-room solve that
// finds no plan in its time, is planned by the flex MPC, and the plan's source says which.
class RoomPlanPlanner : public FlexPlanner {
 public:
  RoomPlanPlanner(RoomPlanMpc mpc, FlexMpc fallback)
      : mpc_(std::move(mpc)), fallback_(std::move(fallback)) {}

  StatusOr<BudgetPlan> Plan(const FlexRequest& r) const override {
    const HouseConfig& house = mpc_.house();
    const int n = mpc_.model().room_count();
    const int horizon = static_cast<int>(r.ambient_temperature_k.size());
    std::string why_not;
    if (r.multizone_state_k.size() != 2 * n) {
      why_not = "no multi-zone estimate yet";
    } else if (static_cast<int>(r.room_reference_k.size()) != horizon) {
      why_not = "no per-room references";
    } else {
      RoomPlanInput in;
      in.flex = FlexInputFor(house, r);
      in.multizone_state_k = r.multizone_state_k;
      in.room_reference_k.resize(n, horizon);
      for (int j = 0; j < horizon; ++j) {
        if (static_cast<int>(r.room_reference_k[j].size()) != n) {
          return InvalidArgument("room_reference_k needs one value per room at every hour");
        }
        for (int i = 0; i < n; ++i) in.room_reference_k(i, j) = r.room_reference_k[j][i];
      }
      if (!r.room_heat_disturbance_w.empty()) {
        in.room_heat_w = Eigen::Map<const Eigen::VectorXd>(r.room_heat_disturbance_w.data(),
                                                           r.room_heat_disturbance_w.size());
      }
      if (mpc_.model().has_daily_gains()) {
        in.room_gains_w.resize(n, horizon);
        const auto hour_s = static_cast<int64_t>(std::llround(house.flex_mpc.sample_time_s));
        for (int j = 0; j < horizon; ++j) {
          in.room_gains_w.col(j) = mpc_.model().DailyGainsW(r.hour_start_s + j * hour_s);
        }
      }
      FlexMpcSolveOptions options;
      options.time_budget_ms = r.time_budget_ms;
      StatusOr<RoomPlanResult> result = mpc_.Solve(in, options);
      if (result.ok()) {
        BudgetPlan plan =
            PlanFromResult(result->plan, r.hour_start_s, house.flex_mpc.sample_time_s);
        plan.source = "room_plan";
        for (size_t j = 0; j < plan.points.size(); ++j) {
          const Eigen::VectorXd heat = result->room_heat_w.col(static_cast<Eigen::Index>(j));
          plan.points[j].room_heat_power_w.assign(heat.data(), heat.data() + heat.size());
        }
        return plan;
      }
      if (result.status().code() == StatusCode::kInvalidArgument) return result.status();
      why_not = result.status().message();
    }
    FlexMpcInput in = FlexInputFor(house, r);
    FlexMpcSolveOptions options;
    options.time_budget_ms = r.time_budget_ms;
    StatusOr<FlexMpcResult> result = fallback_.Solve(in, options);
    if (!result.ok()) return result.status();
    BudgetPlan plan = PlanFromResult(*result, r.hour_start_s, house.flex_mpc.sample_time_s);
    plan.source = "flex_mpc";
    plan.note = "per-room plan not used: " + why_not + "; planned for the mean room";
    return plan;
  }

 private:
  RoomPlanMpc mpc_;
  FlexMpc fallback_;
};

class ComfortMpcPlanner : public ComfortPlanner {
 public:
  explicit ComfortMpcPlanner(ComfortMpc mpc) : mpc_(std::move(mpc)) {}

  StatusOr<ComfortDecision> Decide(const ComfortRequest& r) const override {
    ComfortMpcInputs in;
    in.state_k = r.multizone_state_k;
    for (size_t l = 0; l < r.ambient_temperature_k.size(); ++l) {
      in.forecast.push_back({r.solar_intensity[l], r.ambient_temperature_k[l]});
    }
    in.room_reference_k =
        Eigen::Map<const Eigen::VectorXd>(r.references_k.data(), r.references_k.size());
    if (!r.step_references_k.empty()) {
      in.room_reference_per_step_k.resize(in.room_reference_k.size(),
                                          static_cast<Eigen::Index>(r.step_references_k.size()));
      for (size_t l = 0; l < r.step_references_k.size(); ++l) {
        if (r.step_references_k[l].size() != r.references_k.size()) {
          return InvalidArgument("step_references_k needs one value per room at every step");
        }
        in.room_reference_per_step_k.col(static_cast<Eigen::Index>(l)) =
            Eigen::Map<const Eigen::VectorXd>(r.step_references_k[l].data(),
                                              r.step_references_k[l].size());
      }
    }
    in.heat_budget_w =
        Eigen::Map<const Eigen::VectorXd>(r.heat_budget_w.data(), r.heat_budget_w.size());
    if (!r.room_heat_disturbance_w.empty()) {
      in.room_heat_w = Eigen::Map<const Eigen::VectorXd>(r.room_heat_disturbance_w.data(),
                                                         r.room_heat_disturbance_w.size());
    }
    const MultiZoneModel& model = mpc_.model();
    if (model.has_daily_gains()) {
      // The learnt routine is known ahead like the weather: one column per step.
      const int steps = static_cast<int>(r.heat_budget_w.size());
      const auto step_s = static_cast<int64_t>(std::llround(model.sample_time_s()));
      in.room_heat_per_step_w.resize(model.room_count(), steps);
      for (int l = 0; l < steps; ++l) {
        in.room_heat_per_step_w.col(l) = model.DailyGainsW(r.time_s + l * step_s);
      }
    }
    in.min_heat_w = r.min_heat_w;
    in.min_first_supply_k = r.min_first_supply_k;
    in.supply_lower_k = r.supply_lower_k;
    in.supply_upper_k = r.supply_upper_k;
    in.first_supply_choices_k = r.first_supply_choices_k;
    if (std::any_of(r.valve_fixed.begin(), r.valve_fixed.end(), [](int8_t v) { return v >= 0; })) {
      in.valve_fixed = r.valve_fixed;
    }
    ComfortMpcOptions options;
    options.time_budget_ms = r.time_budget_ms;
    StatusOr<ComfortMpcResult> result = mpc_.Solve(in, options);
    if (!result.ok()) return result.status();
    ComfortDecision d;
    d.valves_open = result->valves_open;
    d.supply_temperature_k.assign(
        result->supply_temperature_k.data(),
        result->supply_temperature_k.data() + result->supply_temperature_k.size());
    d.outcome = result->outcome;
    d.solve_time_ms = result->solve_time_ms;
    d.min_heat_relaxed = result->min_heat_relaxed;
    for (const SoftConstraintViolation& v : result->violations) {
      if (!d.violated.empty()) d.violated += ", ";
      d.violated += v.constraint + " room " + mpc_.model().room_ids()[v.room] + " by " +
                    std::to_string(v.amount_k) + " K";
    }
    return d;
  }

 private:
  ComfortMpc mpc_;
};

}  // namespace

std::unique_ptr<FlexPlanner> MakeFlexPlanner(const HouseConfig& house) {
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  if (!mpc.ok()) return nullptr;
  if (ResolvedUpperLayer(house) == UpperLayer::kPerRoom) {
    StatusOr<RoomPlanMpc> per_room = RoomPlanMpc::Create(house);
    if (!per_room.ok()) return nullptr;
    return std::make_unique<RoomPlanPlanner>(std::move(per_room).value(), std::move(mpc).value());
  }
  return std::make_unique<FlexMpcPlanner>(std::move(mpc).value());
}

std::unique_ptr<ComfortPlanner> MakeComfortPlanner(const HouseConfig& house) {
  StatusOr<ComfortMpc> mpc = ComfortMpc::Create(house);
  if (!mpc.ok()) return nullptr;
  return std::make_unique<ComfortMpcPlanner>(std::move(mpc).value());
}

}  // namespace heatmpc
