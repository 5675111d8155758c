// Adapters from the concrete MPCs to the planner interfaces ControlLoop uses.
#include <algorithm>
#include <cmath>
#include <memory>

#include "core/control/comfort_mpc.h"
#include "core/control/flex_mpc.h"
#include "core/control/planners.h"
#include "core/control/room_plan_mpc.h"
#include "core/house/house.h"

namespace heatmpc {
namespace {

// A plan for the API and the comfort layer from the MPC's hours.
BudgetPlan PlanFromResult(const FlexMpcResult& result, int64_t hour_start_s, double step_s) {
  BudgetPlan plan;
  plan.time_step_s = step_s;
  plan.energy_cost_dkk = result.energy_cost_dkk;
  plan.export_income_dkk = result.export_income_dkk;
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
    p.export_power_w = h.export_power_w;
    p.export_price_dkk_per_kwh = h.export_price_dkk_per_kwh;
    p.mean_room_temperature_k = h.mean_room_temperature_k;  // at the end of the hour
    p.mean_floor_temperature_k = h.floor_temperature_k;
    plan.points.push_back(p);
  }
  return plan;
}

class FlexMpcPlanner : public FlexPlanner {
 public:
  explicit FlexMpcPlanner(FlexMpc mpc) : mpc_(std::move(mpc)) {}

  StatusOr<BudgetPlan> Plan(const FlexPlanRequest& r) const override {
    StatusOr<FlexMpcResult> result = mpc_.Solve(r.input.flex, r.options);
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

  StatusOr<BudgetPlan> Plan(const FlexPlanRequest& r) const override {
    const HouseConfig& house = mpc_.house();
    const int n = mpc_.model().room_count();
    const auto horizon = static_cast<Eigen::Index>(r.input.flex.ambient_temperature_k.size());
    std::string why_not;
    if (r.input.multizone_state_k.size() != 2 * n) {
      why_not = "no multi-zone estimate yet";
    } else if (r.input.room_reference_k.cols() != horizon) {
      why_not = "no per-room references";
    } else {
      StatusOr<RoomPlanResult> result = mpc_.Solve(r.input, r.options);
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
    StatusOr<FlexMpcResult> result = fallback_.Solve(r.input.flex, r.options);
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

  StatusOr<ComfortDecision> Decide(const ComfortMpcInputs& in,
                                   const ComfortMpcOptions& options) const override {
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
