#pragma once
// The control hierarchy of one house (thesis chapter 5 and section 10.1; docs/closed-loop.md):
// used unchanged by the closed-loop simulator and by the server.
//
// Every 15-minute slot (Step):
//   1. EKF measurement update with the slot's room temperatures (eq. 6.6), when present.
//   2. At a new hour: KF on the single-zone model (chapter 7), then the flex MPC plans the
//      next horizon (chapter 9): heat budget and heat-pump on/off.
//   3. If the plan has the heat pump on this hour: the comfort MPC chooses valves and supply
//      temperature tracking room references and the plan's P_h for the 4 quarter-hours
//      ahead (Figure 10.1); otherwise the setpoint is "flex_off".
//   4. EKF time update with the input actually commanded (eq. 6.7).
// During a requested excitation day (ControlStepInputs::excitation_start_s) step 3 gives
// way to the excitation schedule (a rotation after thesis Table 2.1, each room a 6 h square
// wave lagging the one before; core/control/excitation_schedule.h) inside the comfort band
// (source "excitation"); frost-safe heating and the switching guard still come first.
// The grid operator's locks and caps (ControlStepInputs::grid_limits) come last and
// override every path: a locked slot has the heat pump off.
// Forecasts shorter than a horizon are extended (persistence of the last point, or the
// same hour a day earlier for prices) and the result says so. A solver that fails, is
// infeasible or runs past its budget gives a rule-based fallback setpoint with a reason;
// the next step tries again. The heat pump is never restarted inside its minimum off-time.
//
// The object holds configuration only; everything that changes is in ControlLoopState, a
// plain value that is stored and restored (EncodeControlLoopState round-trips it exactly).
//
// Thread-safety: a ControlLoop is immutable and may be shared; each ControlLoopState is
// used by one thread at a time.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/control/following.h"
#include "core/estimation/estimator_state.h"
#include "core/house/house.h"
#include "core/signals/signals.h"

namespace heatmpc {

struct ControlLoopState {
  int64_t last_step_s = 0;    // start of the last slot stepped; 0 = never
  int64_t last_hourly_s = 0;  // start of the last hour the upper layer ran; 0 = never
  EstimatorState ekf;         // multi-zone EKF (prediction for the next slot after a step)
  EstimatorState kf;          // single-zone KF
  std::optional<BudgetPlan> plan;
  // Heat pump on/off as commanded: current state and when it last switched.
  bool heat_pump_on = false;
  std::optional<int64_t> heat_pump_switched_s;  // none: never switched (no constraint)
  Setpoints last_setpoints;
  int64_t last_measurement_s = 0;  // time of the newest measurement used
  // Heat delivered over the current hour so far, for the KF's input (eq. 7.3): J and s.
  double hour_heat_j = 0.0;
  double hour_heat_s = 0.0;
  // Did the house follow its commands (core/control/following.h)? Stored with the rest, so
  // a restart or a model switch keeps the mismatch timers and the valves planned as they are.
  FollowingState following;
};

struct ControlStepInputs {
  int64_t time_s = 0;                // any time inside the slot; the slot start is derived
  Measurement measurement;           // newest sample in or before the slot (any subset)
  Forecasts forecasts;               // as known now
  std::vector<double> references_k;  // one per room, house order: in force now
  // The references over the horizon when a schedule is known (issue 16, item 11): entry j
  // holds every room's reference in force at slot + j * slot_s (house order), j = 0 at the
  // slot of time_s, so entry 0 should equal references_k. The flex MPC tracks the
  // area-weighted mean in force at the end of each of its hours and the comfort MPC each
  // room's at the end of each of its steps, so the house is warm when a setback ends
  // rather than starting to heat then. Past the last entry the last one holds. Empty:
  // references_k over the whole horizon (what a PUT .../references alone gives).
  // ReferenceTrajectorySlots() says how many entries cover both horizons.
  std::vector<std::vector<double>> reference_trajectory_k;
  // The requested excitation day's start (docs/identification.md): during the 24 h from
  // its slot the valves follow ExcitationSchedule under the comfort guard instead of the
  // comfort MPC. Stale data (frost-safe heating) and the heat pump's switching limits keep
  // priority. None: no excitation day.
  std::optional<int64_t> excitation_start_s;
  // The grid operator's limits on the heat pump (core/control/grid_limits.h): the house
  // file's windows and the pushed intervals, as absolute intervals (MergeGridLimits), over
  // at least [start of the slot's hour, that + the flex MPC's horizon + one hour): the plan
  // starts at the hour. In a slot that overlaps a lock the
  // heat pump is off whatever produced the setpoint (reason "grid lock until HH:MM"); under
  // a cap the supply is lowered until the heat pump model's electric power fits it (off
  // when the cap is below its minimum); the flex MPC plans with both. Empty: no limits.
  std::vector<GridLimitInterval> grid_limits;
  // The tariffs in force (docs/prices.md, "The bill's price"): the export prices of the
  // flex layer follow them. None: the house file's.
  std::optional<TariffConfig> tariffs;
};

struct ControlStepResult {
  Setpoints setpoints;
  bool hourly_ran = false;         // KF and flex MPC ran in this step
  std::optional<BudgetPlan> plan;  // the new plan when hourly_ran
  std::vector<std::string> notes;  // e.g. "weather forecast extended by persistence 6 h"
  std::vector<RoomEstimate> estimates;
  double mean_room_temperature_k = 0.0;
  double mean_floor_temperature_k = 0.0;
  double step_time_ms = 0.0;      // the whole step (estimators, solvers, guards), wall time
  std::vector<RoomStatus> rooms;  // one per room: cold, ok or warm, and why
  FollowingState following;       // after this step's sample
};

// Staleness and frost-safe heating come from the house's operation settings.
struct ControlLoopOptions {
  // Run the MPC layers; false gives the rule-based fallback at every step (diagnostics).
  bool use_mpc = true;
};

class FlexPlanner;
class ComfortPlanner;

// The two MPC layers a loop uses. Null members get the production MPCs (FlexMpc and
// ComfortMpc); tests inject fakes (a throwing planner, a scripted plan).
struct ControlLoopPlanners {
  std::shared_ptr<const FlexPlanner> flex;
  std::shared_ptr<const ComfortPlanner> comfort;
};

class ControlLoop {
 public:
  static StatusOr<std::unique_ptr<ControlLoop>> Create(const HouseConfig& house,
                                                       const ControlLoopOptions& options = {},
                                                       ControlLoopPlanners planners = {});
  ~ControlLoop();

  const HouseConfig& house() const;
  // Length of one slot, s (the comfort layer's sample time, 900 by default).
  double slot_s() const;
  // Start of the slot containing time_s.
  int64_t SlotStart(int64_t time_s) const;
  // Entries of ControlStepInputs::reference_trajectory_k that cover the flex MPC's horizon
  // from any slot of its first hour, up to the end of its last hour.
  int ReferenceTrajectorySlots() const;

  ControlLoopState InitialState(int64_t time_s) const;
  // Runs the step for the slot containing inputs.time_s. A slot at or before
  // state->last_step_s is refused (FailedPrecondition): issued setpoints are never rewritten.
  // A planner that fails or throws gives the rule-based fallback with the reason; no
  // exception leaves Step from the planners.
  StatusOr<ControlStepResult> Step(const ControlStepInputs& inputs, ControlLoopState* state) const;
  // The last line of defence when Step itself could not finish (it threw): the rule-based
  // fail-safe setpoint (room thermostats on the valves, heating curve) for the slot, with
  // `reason`, under the same minimum on/off-time guard; the estimators are left as they
  // were and predict across the slot at the next step. Refused like Step for a slot
  // already stepped.
  StatusOr<ControlStepResult> FailSafeStep(const ControlStepInputs& inputs, ControlLoopState* state,
                                           const std::string& reason) const;
  // Whether state is of this loop's house: estimator sizes match its model.
  bool Fits(const ControlLoopState& state) const;
  // The current estimates without stepping.
  std::vector<RoomEstimate> Estimates(const ControlLoopState& state) const;

 private:
  struct Impl;
  explicit ControlLoop(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Exact text form of the whole state, for storage.
std::string EncodeControlLoopState(const ControlLoopState& state);
StatusOr<ControlLoopState> DecodeControlLoopState(const std::string& text);

}  // namespace heatmpc
