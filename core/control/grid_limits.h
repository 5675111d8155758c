#pragma once
// The grid operator's limits on the heat pump as the controller takes them (issue 24,
// docs/flex-mpc.md "Grid limits", docs/house-file.md "grid_limits"): lock windows (EVU
// lock: the compressor must not run) and electric power caps (German section 14a: dimmed
// to e.g. 4200 W, never to 0 W), each over an absolute interval [from_s, to_s)
// (GridLimitInterval, core/house/actuation.h). They come from the house file's weekly
// windows in Danish local time and from intervals pushed over REST/MQTT; these functions
// expand, merge, validate and query them, and apply them to a setpoint.
//
// Several intervals may overlap; every query takes the most restrictive: a step is locked
// when any lock overlaps it, and its cap is the smallest cap overlapping it.
//
// Thread-safety: pure functions of their arguments.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/house/actuation.h"
#include "core/house/house.h"
#include "core/signals/signals.h"

namespace heatmpc {

// The house file's windows as absolute intervals: every one that overlaps [from_s, to_s),
// sorted by start. A window belongs to the local day it starts on; one whose end is at or
// before its start runs past midnight into the next day. Local time is Europe/Copenhagen
// (CopenhagenUtcOffsetS); a window edge in the hour skipped in spring lies at the first
// instant after it, one in the hour repeated in autumn at its first occurrence.
std::vector<GridLimitInterval> ExpandGridLimitWindows(const GridLimitsConfig& config,
                                                      int64_t from_s, int64_t to_s);

// The list the control loop takes (ControlStepInputs::grid_limits): the house file's
// windows over [from_s, to_s) and the pushed intervals that overlap it, sorted by start.
std::vector<GridLimitInterval> MergeGridLimits(const GridLimitsConfig& config,
                                               const std::vector<GridLimitInterval>& pushed,
                                               int64_t from_s, int64_t to_s);

// What the limits mean for each step [start_s + j step_s, start_s + (j + 1) step_s),
// j = 0..steps-1: locked when any part of the step lies in a lock (conservative: the whole
// step is off), and the smallest cap overlapping the step (+infinity: none). The flex MPC
// takes them as FlexMpcInput::heat_pump_locked and electric_power_max_w.
struct GridLimitSteps {
  std::vector<bool> locked;
  std::vector<double> electric_power_max_w;
  bool any() const;  // some step is locked or capped
};
GridLimitSteps GridLimitsForSteps(const std::vector<GridLimitInterval>& limits, int64_t start_s,
                                  int64_t step_s, int steps);

// When the lock that overlaps [from_s, to_s) ends, following the locks that overlap or
// touch it (a lock until 19:00 and another from 19:00 to 20:00 end at 20:00); nullopt when
// no lock overlaps the interval.
std::optional<int64_t> LockOverlapping(const std::vector<GridLimitInterval>& limits, int64_t from_s,
                                       int64_t to_s);
// The smallest cap overlapping [from_s, to_s), W, and when it ends (the end of the
// smallest cap's interval); cap +infinity when none.
struct ElectricCap {
  double electric_power_max_w = 0.0;
  int64_t until_s = 0;
};
ElectricCap ElectricCapOverlapping(const std::vector<GridLimitInterval>& limits, int64_t from_s,
                                   int64_t to_s);

// Problems of pushed intervals, each with the JSON pointer of the field to blame
// (prefix + "/3/to_s"): to_s after from_s, at most 24 h long; a cap (lock false) finite and
// > 0 W (a cap of 0 W is a lock and must be sent as one); and on no Danish local day more
// locks than config.max_locks_per_day, counting the house file's windows on that day and
// the pushed ones, overlapping or touching locks as one (the first pushed lock beyond the
// limit is blamed, at prefix + "/i"). A lock belongs to the local day it starts on.
FieldProblems ValidateGridLimitIntervals(const std::vector<GridLimitInterval>& pushed,
                                         const GridLimitsConfig& config, const std::string& prefix);

// The time of day in Danish local time, "HH:MM" (for reasons such as "grid lock until 19:00").
std::string DanishClockTime(int64_t time_s);

// The highest supply temperature in [lowest_supply_k, requested_supply_k] whose electric
// power stays at or below cap_w: the heat the open circuits take at supply T,
// heat_w_at_supply(T) (rising in T), needs P_e = eq. 4.22 at COP_carnot(T, T_a) (eq. 4.17;
// lift at least 5 K, as the flex MPC), P_e,min when it is less than the minimum output (the
// compressor runs at its minimum) and P_e,max when more than the maximum; P_e rises with T.
// off: the cap is below P_e,min, so not even the minimum output fits. lowered: the supply
// had to come down. fits: false when even lowest_supply_k needs more than the cap (the
// supply is then lowest_supply_k).
struct CappedSupply {
  bool off = false;
  bool lowered = false;
  bool fits = true;
  double supply_temperature_k = 0.0;
  double electric_power_w = 0.0;  // at the returned supply (0 when off)
};
CappedSupply LimitSupplyToElectricCap(const HeatPumpConfig& heat_pump, double cap_w,
                                      double requested_supply_k, double lowest_supply_k,
                                      double ambient_k,
                                      const std::function<double(double)>& heat_w_at_supply);

// What ApplyGridLimits needs to hold a setpoint under a cap.
struct GridCapContext {
  double ambient_k = 273.15;
  // Heat the given open valves take at a supply temperature, W (rising in the supply).
  std::function<double(const std::vector<bool>& valves_open, double supply_k)> heat_w;
  // The cap does not push the supply command below this while it can close valves instead
  // (a running compressor stops when its supply is commanded much below the water's,
  // ComfortMpcInputs::min_first_supply_k); at most the pump's minimum supply: none.
  double lowest_supply_k = 0.0;
  // Rooms whose valves may close to fit the cap at lowest_supply_k, first to close first
  // (the warmest against its reference); one valve always stays open.
  std::vector<int> closable_rooms;
};

// The grid limits applied to a setpoint for the slot [slot_s, slot_end_s), whatever
// produced it (comfort MPC, flex off, fallback, frost-safe heating, excitation day): in a
// slot that overlaps a lock, the heat pump off with its valves closed and the reason
// "grid lock until HH:MM" (before any reason it had); under a cap below P_e,min, off
// likewise ("grid cap ..."); under a cap it can run at, the supply lowered by
// LimitSupplyToElectricCap down to cap.lowest_supply_k, then valves of cap.closable_rooms
// closed, then the supply lowered further (the cap wins). Returns a note for people when
// the setpoint changed (empty otherwise).
std::string ApplyGridLimits(const HouseConfig& house, const std::vector<GridLimitInterval>& limits,
                            int64_t slot_s, int64_t slot_end_s, const GridCapContext& cap,
                            Setpoints* s);

// The most heat the heat pump gives at electric power cap_w with the supply at its maximum
// (the lowest Carnot COP it sees, so the heat at any lower supply needs no more than cap_w),
// W; +infinity for no cap (cap_w >= P_e,max). A heat budget above it cannot be met under
// the cap.
double HeatUnderElectricCapW(const HeatPumpConfig& heat_pump, double cap_w, double ambient_k);

}  // namespace heatmpc
