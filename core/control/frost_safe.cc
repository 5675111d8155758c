#include "core/control/frost_safe.h"

#include <cmath>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/control/actuation.h"
#include "core/control/grid_limits.h"
#include "core/control/internal/fallback_rule.h"

namespace heatmpc {

Setpoints FrostSafeSetpoints(const HouseConfig& house, const FrostSafeInputs& in,
                             const std::string& reason) {
  const RuleBasedOptions curve = RuleBasedOptions::CommissionedFor(house);
  const std::vector<double> frost(house.rooms.size(),
                                  KelvinFromCelsius(house.operation.frost_reference_c));
  FallbackInputs fi{in.room_temperature_k, frost, in.outdoor_temperature_k};
  fi.room_temperature_k.resize(house.rooms.size(), frost.front());
  const FallbackDecision d = FallbackRule(house, curve, fi);
  Setpoints s;
  s.time_s = in.slot_s;
  s.valid_until_s = in.slot_s + std::llround(house.comfort_mpc.sample_time_s);
  s.heat_pump_on = d.heat_demand;
  s.supply_temperature_k = d.supply_temperature_k;
  s.valves_open = d.valves_open;
  s.source = SetpointSource::kFallback;
  s.stale = true;
  s.reason = reason;
  // Never restart inside the minimum off-time (section 4.3.2), stale or not.
  if (s.heat_pump_on && !in.heat_pump_on && in.heat_pump_switched_s) {
    const int64_t allowed_s =
        *in.heat_pump_switched_s + std::llround(house.heat_pump.min_off_time_s);
    if (in.slot_s < allowed_s) {
      s.heat_pump_on = false;
      s.valves_open.assign(house.rooms.size(), false);
      s.reason += "; minimum off-time: the heat pump may restart at " + FormatTime(allowed_s);
    }
  }
  if (!in.grid_limits.empty()) {
    // Heat into the open circuits c q b (T_s - T_f) with the rooms for the floors: floors
    // that heat are warmer than their rooms, so this overstates the heat and P_e.
    GridCapContext cap;
    cap.ambient_k = in.outdoor_temperature_k;
    cap.heat_w = [&](const std::vector<bool>& open, double supply_k) {
      double heat_w = 0.0;
      for (size_t i = 0; i < house.rooms.size(); ++i) {
        if (!open[i]) continue;
        const RoomConfig& r = house.rooms[i];
        heat_w += house.water_specific_heat_j_per_kg_k * r.nominal_flow_kg_per_s * r.floor_bias *
                  (supply_k - fi.room_temperature_k[i]);
      }
      return heat_w;
    };
    ApplyGridLimits(house, in.grid_limits, s.time_s, s.valid_until_s, cap, &s);
  }
  s.actuation = TranslateSetpoints(house, s, in.outdoor_temperature_k, frost);
  return s;
}

}  // namespace heatmpc
