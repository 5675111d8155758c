#pragma once
// How heatmpc's decisions reach the hardware of a real house (the house file's optional
// "actuation" section, docs/installation.md): which kind of valve actuators the rooms have
// and which input the heat pump takes, and the grid operator's limits on the heat pump
// (the "grid_limits" section). The default of every field is today's behaviour: one relay
// per circuit and a supply-temperature setpoint, no grid limits.
//
// Thread-safety: plain values.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace heatmpc {

// Rooms: one on/off output per circuit (Shelly relays, a manifold controller), or the
// room's own thermostat, which heatmpc can only give a target temperature.
enum class ValveActuation { kRelays, kRoomThermostats };
// Heat pump: the supply temperature itself; an offset on the pump's own heating curve
// (Nibe, Daikin Altherma, Vaillant via ebus, Panasonic via HeishaMon); the two SG-Ready
// relays; or an enable relay with the pump on its own curve.
enum class HeatPumpActuation { kSupplySetpoint, kHeatingCurveOffset, kSgReady, kEnableRelay };

const char* ValveActuationName(ValveActuation a);        // "relays", "room_thermostats"
const char* HeatPumpActuationName(HeatPumpActuation a);  // "supply_setpoint", ...

// One point of the pump's own heating curve: the supply it makes at an outdoor temperature.
// Between points the curve is linear, beyond the end points flat.
struct HeatingCurvePoint {
  double outdoor_c = 0.0;
  double supply_c = 0.0;
};

// A room thermostat with a hysteresis: it opens its valve below target - deadband/2 and
// closes it above target + deadband/2. heatmpc sets target = reference + shift to open and
// reference - shift to close; shift must exceed the comfort band plus half the deadband so
// that a commanded state holds everywhere inside the band.
struct RoomThermostatActuationConfig {
  double shift_k = 3.0;
  double deadband_k = 0.5;
  double target_min_c = 5.0;  // what the thermostat accepts
  double target_max_c = 30.0;
};

struct HeatingCurveOffsetConfig {
  double offset_min_k = -10.0;
  double offset_max_k = 10.0;
  double offset_step_k = 1.0;  // the pump takes whole multiples of this
};

// SG-Ready (BWP): state 1 (relays 1:0) lock, 2 (0:0) normal operation on the pump's own
// curve, 3 (0:1) recommended on (the pump raises its supply by state3_boost_k), 4 (1:1)
// forced on (state4_boost_k).
struct SgReadyConfig {
  double state3_boost_k = 3.0;
  double state4_boost_k = 6.0;
  bool lock_allowed = true;    // may heatmpc use state 1 (some utilities reserve it)
  bool state4_allowed = true;  // some installers disable forced operation
};

// When the house is judged not to follow its commands (docs/installation.md).
struct FollowingConfig {
  // A mismatch must persist this long before the status turns not_following, s.
  double not_following_after_s = 5400.0;
  // The supply may lag or miss its setpoint by this much before it counts as a mismatch, K.
  double supply_tolerance_k = 3.0;
};

struct ActuationConfig {
  ValveActuation valves = ValveActuation::kRelays;
  RoomThermostatActuationConfig room_thermostats;
  HeatPumpActuation heat_pump = HeatPumpActuation::kSupplySetpoint;
  // The pump's own heating curve (required for heating_curve_offset, sg_ready and
  // enable_relay), sorted by outdoor temperature, at least two points.
  std::vector<HeatingCurvePoint> heating_curve;
  HeatingCurveOffsetConfig curve_offset;
  SgReadyConfig sg_ready;
  FollowingConfig following;
  // Whether the hardware takes anything but the plain setpoints (a supply setpoint and a
  // relay per circuit): then only the profile's commands (Setpoints::actuation) drive it.
  bool HasInstallationProfile() const {
    return heat_pump != HeatPumpActuation::kSupplySetpoint || valves != ValveActuation::kRelays;
  }
};

// The pump's own curve at an outdoor temperature, C (linear between points, flat beyond).
double HeatingCurveSupplyC(const std::vector<HeatingCurvePoint>& curve, double outdoor_c);

// A grid operator's window: the heat pump locked out (EVU lock) or its electric power capped
// (German section 14a: dimmed to 4.2 kW, never to 0 W) on the given weekdays between two
// Danish local times (Europe/Copenhagen; end before start runs past midnight).
struct GridLimitWindowConfig {
  std::vector<int> weekdays;  // 0 = Monday .. 6 = Sunday; empty: every day
  int start_minute = 0;       // minutes after local midnight, 0-1439
  int end_minute = 0;
  bool lock = false;  // true: no compressor operation; false: electric_power_max_w
  double electric_power_max_w = 0.0;
};

struct GridLimitsConfig {
  std::vector<GridLimitWindowConfig> windows;
  // The utility may lock at most this many times a day (contracts say 3); windows pushed
  // over REST/MQTT beyond it are refused.
  int max_locks_per_day = 3;
};

// A grid limit over an absolute interval [from_s, to_s), as the controller takes it: from
// the house file's windows or pushed over REST/MQTT like a forecast.
struct GridLimitInterval {
  int64_t from_s = 0;
  int64_t to_s = 0;
  bool lock = false;
  double electric_power_max_w = 0.0;  // when !lock
};

}  // namespace heatmpc
