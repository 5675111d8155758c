#pragma once
// From heatmpc's decision (Setpoints: heat pump on/off, a supply temperature, one valve
// state per room) to the commands the house's hardware takes (ActuationCommands, for the
// profile of the house file's "actuation" section; docs/installation-profiles.md), and
// the other way round: which supply temperatures a profile can deliver at all, so that the
// comfort MPC only plans those (AllowedSupply).
//
// Heat pump profiles:
//   supply_setpoint       enable = on, the supply temperature as planned (today's output).
//   heating_curve_offset  the offset on the pump's own curve, a multiple of offset_step_k in
//                         [offset_min_k, offset_max_k], nearest to planned - curve(T_out);
//                         off: enable = false and the lowest offset (a pump wired without
//                         an enable input then runs as cool as it can, and with every valve
//                         closed it has no flow and its flow switch keeps it off).
//   sg_ready              off: state 1 (lock) where lock_allowed, else state 2 with every
//                         valve closed (no flow: the pump idles); on: state 2, 3 or 4,
//                         whichever supply (curve, curve + state3_boost_k, curve +
//                         state4_boost_k) is nearest the planned one.
//   enable_relay          enable = on; the pump runs on its own curve.
// Valve profiles:
//   relays                one output per room = valves_open.
//   room_thermostats      target = reference + shift_k to open, reference - shift_k to
//                         close, clamped into [target_min_c, target_max_c]. Inside the
//                         comfort band the thermostat (deadband < 2 (shift - band)) then
//                         does what was commanded; outside it the thermostat's own rule
//                         wins (a room colder than reference - shift + deadband/2 opens
//                         even when told to close, one warmer than reference + shift -
//                         deadband/2 closes even when told to open): a safety net, not a
//                         fault.
//
// Thread-safety: free functions.

#include <vector>

#include "core/control/comfort_mpc.h"
#include "core/house/house.h"
#include "core/signals/signals.h"

namespace heatmpc {

// The supply temperatures the house's heat-pump profile can deliver at an outdoor
// temperature, K.
struct SupplyChoices {
  // false (supply_setpoint): the pump's whole supply range, continuous; the fields below
  // then hold that range and no choices.
  bool restricted = false;
  double lower_k = 0.0;  // the least and the most of what can be delivered
  double upper_k = 0.0;
  // Sorted ascending: the supplies the profile can be told to make now (the offset grid,
  // the SG-Ready states' supplies, the curve alone). Empty when continuous.
  std::vector<double> choices_k;
};
SupplyChoices AllowedSupply(const HouseConfig& house, double outdoor_temperature_k);

// Restricts the comfort MPC's supply temperatures to AllowedSupply(house, outdoor) (no
// change for supply_setpoint).
void RestrictToProfile(const HouseConfig& house, double outdoor_temperature_k,
                       ComfortMpcInputs* inputs);

// The commands of the house's profiles for setpoints s. reference_k: one per room, the
// references in force (room thermostats' targets are built around them; a missing or
// non-finite entry uses the house's default reference). Exactly the fields of the two
// profiles are set (heat_pump_enable also for heating_curve_offset, see above).
ActuationCommands TranslateSetpoints(const HouseConfig& house, const Setpoints& s,
                                     double outdoor_temperature_k,
                                     const std::vector<double>& reference_k);

// The SG-Ready state's supply on the pump's own curve, K (state 1: none, returns 0).
double SgReadySupplyK(const HouseConfig& house, int state, double outdoor_temperature_k);

}  // namespace heatmpc
