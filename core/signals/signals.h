#pragma once
// The values that flow through the control hierarchy (docs/closed-loop.md, "One step"):
// measurements and forecasts in, setpoints out. SI units and kelvin inside; the API layer
// converts to and from degrees Celsius. Times are seconds since the Unix epoch, UTC.
//
// These are shared by the closed-loop simulator, the rule-based baseline, the MPC
// hierarchy (ControlLoop) and the server, so that all of them speak the same language.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace heatmpc {

// One sample from the house; any field may be missing (docs/api.md, "Measurements").
struct Measurement {
  int64_t time_s = 0;
  std::vector<std::optional<double>> room_temperature_k;  // one per room, house order
  std::optional<double> outdoor_temperature_k;
  std::optional<double> solar_irradiance_w_m2;  // global horizontal
  std::optional<double> supply_temperature_k;
  std::optional<double> return_temperature_k;
  std::optional<double> heat_pump_electric_power_w;
  std::optional<double> pv_power_w;
  std::vector<std::optional<bool>> valves_open;  // one per room, house order
};

struct WeatherPoint {
  int64_t time_s = 0;
  double outdoor_temperature_k = 0.0;
  double solar_irradiance_w_m2 = 0.0;
};
struct PricePoint {
  int64_t time_s = 0;  // start of the hour the price holds for
  double price_dkk_per_kwh = 0.0;
};
struct PvPoint {
  int64_t time_s = 0;
  double pv_power_w = 0.0;
};

// Forecasts as known at decision time; each list is sorted by time.
struct Forecasts {
  int64_t issued_at_s = 0;
  std::vector<WeatherPoint> weather;
  std::vector<PricePoint> prices;
  std::vector<PvPoint> pv;
};

enum class SetpointSource {
  kInitial,     // nothing computed yet
  kComfortMpc,  // the comfort MPC chose valves and supply temperature
  kFlexOff,     // the flex plan has the heat pump off this hour
  kFallback,    // a rule-based setpoint because the MPC could not be used (see reason)
  kRuleBased,   // the rule-based baseline controller (simulation comparisons)
  // The excitation day's rotation of valve openings under the comfort guard
  // (core/control/excitation_schedule.h). Last, so stored states keep their numbers.
  kExcitation,
};
const char* SetpointSourceName(SetpointSource source);

// The setpoints as the house's hardware takes them (core/house/actuation.h,
// docs/installation.md): filled by TranslateSetpoints for the house's actuation profile.
// Exactly the fields of the profile are set; the rest stay empty.
struct ActuationCommands {
  // supply_setpoint: on/off and the supply temperature, K.
  std::optional<double> supply_setpoint_k;
  // heating_curve_offset: the offset on the pump's own curve, K (a multiple of its step),
  // and the supply the curve then gives at the current outdoor temperature, K.
  std::optional<double> curve_offset_k;
  std::optional<double> curve_supply_k;
  // sg_ready: the state 1-4; relay 1 and 2 follow from it (1:0, 0:0, 0:1, 1:1).
  std::optional<int> sg_ready_state;
  // enable_relay (and supply_setpoint's on/off): the pump's enable input.
  std::optional<bool> heat_pump_enable;
  // relays: one output per room, house order (the same as Setpoints::valves_open).
  std::vector<bool> relay_on;
  // room_thermostats: one target per room, house order, K.
  std::vector<double> thermostat_target_k;
};

// What the house is told to do until valid_until_s (docs/api.md, "Control outputs").
struct Setpoints {
  int64_t time_s = 0;
  int64_t valid_until_s = 0;
  bool heat_pump_on = false;
  double supply_temperature_k = 0.0;
  std::vector<bool> valves_open;  // one per room, house order
  SetpointSource source = SetpointSource::kInitial;
  std::string reason;          // why a fallback or stale setpoint was issued; else empty
  bool stale = false;          // no recent measurements: frost-safe heating
  double solve_time_ms = 0.0;  // the MPC solvers' time in the step that issued it, ms
  // Heat the controller expects the heat pump to deliver until valid_until_s, W (the flex
  // plan's P_h for the hierarchy; the baseline's estimate from flow and supply/return).
  // Only for charts and diagnostics; nothing acts on it. Absent when unknown.
  std::optional<double> planned_heat_power_w;
  // The same decision in the commands of the house's actuation profile.
  ActuationCommands actuation;
};

}  // namespace heatmpc

namespace heatmpc {

// How an optimisation ended (both MPCs). Every outcome comes with a usable solution: the
// MPCs always return one; only the proof differs.
enum class SolveOutcome {
  kOptimal,        // proven optimal (to the configured gap)
  kBudgetReached,  // the time or node budget ran out: the best solution found so far
  kNotConverged,   // an inner solver did not converge on some subproblem: the best so far
};
const char* SolveOutcomeName(SolveOutcome outcome);  // "optimal", "budget_reached", ...
// What it means for people, e.g. "time budget reached; best plan so far"; "" for kOptimal.
const char* SolveOutcomeMessage(SolveOutcome outcome);

// One hour of the flex MPC's plan (docs/api.md, "Control outputs").
struct BudgetPoint {
  int64_t time_s = 0;  // start of the hour
  double heat_power_w = 0.0;
  double electric_power_w = 0.0;
  double grid_power_w = 0.0;
  double pv_power_w = 0.0;  // PV used by the heat pump
  bool heat_pump_on = false;
  double price_dkk_per_kwh = 0.0;
  double mean_room_temperature_k = 0.0;   // predicted
  double mean_floor_temperature_k = 0.0;  // predicted
  // The per-room plan's heat into each room's floor, W, in house order (empty for a plan of
  // the mean room).
  std::vector<double> room_heat_power_w;
  // PV the heat pump leaves for the grid, W, and what it earns, DKK/kWh (0 without an
  // export price: the house's tariffs, core/signals/tariffs.h).
  double export_power_w = 0.0;
  double export_price_dkk_per_kwh = 0.0;
};

// The latest hourly plan: the heat budget the comfort MPC follows.
struct BudgetPlan {
  int64_t computed_at_s = 0;
  double time_step_s = 3600.0;
  std::vector<BudgetPoint> points;
  double energy_cost_dkk = 0.0;    // what the plan's grid energy costs at the given prices
  double export_income_dkk = 0.0;  // what its PV exports earn (0 without an export price)
  double tracking_cost_dkk = 0.0;  // its comfort term (sum Q (y - r)^2), DKK
  // The planner's own estimate of a thermostat over the same horizon: electricity, kWh,
  // and what it would cost, DKK. An estimate for people comparing, not a measurement.
  double baseline_energy_kwh = 0.0;
  double baseline_cost_dkk = 0.0;
  SolveOutcome outcome = SolveOutcome::kOptimal;
  double solve_time_ms = 0.0;
  double mean_reference_k = 0.0;  // the area-weighted mean reference it was made for
  std::string source;             // the planner that made it ("flex_mpc", "room_plan")
  // What people should know about how it was made (a per-room plan that fell back to the
  // mean room's, and why); empty when nothing.
  std::string note;

  bool proven_optimal() const { return outcome == SolveOutcome::kOptimal; }

  // The point whose step [time_s, time_s + time_step_s) contains t, or nullptr.
  const BudgetPoint* PointAt(int64_t t) const;
};

// How one room is doing after a step, and why, for people (GET .../setpoints "rooms",
// dashboards, MQTT): its temperature against the band [reference - ComfortConfig::band_cold_k,
// reference + band_warm_k].
enum class RoomComfort { kUnknown, kCold, kOk, kWarm };
const char* RoomComfortName(RoomComfort comfort);  // "unknown", "cold", "ok", "warm"
struct RoomStatus {
  RoomComfort comfort = RoomComfort::kUnknown;
  double temperature_k = 0.0;  // measured when fresh, else the estimate
  bool measured = false;
  double deviation_k = 0.0;  // temperature - reference
  std::string reason;        // what the controller is doing about it; empty when ok
  // When what the reason describes ends (the plan's next heat-pump hour, the end of the
  // minimum off-time), if it has an end.
  std::optional<int64_t> until_s;
};

// The estimate of one room (docs/api.md, "Control outputs").
struct RoomEstimate {
  double temperature_k = 0.0;
  double floor_temperature_k = 0.0;
  double temperature_std_k = 0.0;
  // Heat the estimator finds entering the room beyond what the model explains, W
  // (positive: the room is warmer than modelled; 0 when not estimated).
  double heat_disturbance_w = 0.0;
};

}  // namespace heatmpc
