#include "core/signals/signals.h"

namespace heatmpc {

const char* SetpointSourceName(SetpointSource source) {
  switch (source) {
    case SetpointSource::kInitial:
      return "initial";
    case SetpointSource::kComfortMpc:
      return "comfort_mpc";
    case SetpointSource::kFlexOff:
      return "flex_off";
    case SetpointSource::kFallback:
      return "fallback";
    case SetpointSource::kRuleBased:
      return "rule_based";
    case SetpointSource::kExcitation:
      return "excitation";
  }
  return "unknown";
}

const char* RoomComfortName(RoomComfort comfort) {
  switch (comfort) {
    case RoomComfort::kUnknown:
      return "unknown";
    case RoomComfort::kCold:
      return "cold";
    case RoomComfort::kOk:
      return "ok";
    case RoomComfort::kWarm:
      return "warm";
  }
  return "unknown";
}

const char* SolveOutcomeName(SolveOutcome outcome) {
  switch (outcome) {
    case SolveOutcome::kOptimal:
      return "optimal";
    case SolveOutcome::kBudgetReached:
      return "budget_reached";
    case SolveOutcome::kNotConverged:
      return "not_converged";
  }
  return "unknown";
}

const char* SolveOutcomeMessage(SolveOutcome outcome) {
  switch (outcome) {
    case SolveOutcome::kOptimal:
      return "";
    case SolveOutcome::kBudgetReached:
      return "time budget reached; best solution so far";
    case SolveOutcome::kNotConverged:
      return "an inner solver did not converge on some subproblem; best solution so far";
  }
  return "";
}

const BudgetPoint* BudgetPlan::PointAt(int64_t t) const {
  const auto step_s = static_cast<int64_t>(time_step_s);
  for (const BudgetPoint& p : points) {
    if (p.time_s <= t && t < p.time_s + step_s) return &p;
  }
  return nullptr;
}

}  // namespace heatmpc
