#include "core/control/fallback_rule.h"

#include <algorithm>

#include "core/common/units.h"

namespace heatmpc {

double HeatingCurveSupplyK(const HeatPumpConfig& hp, double ambient_temperature_k) {
  // A low-energy house needs little supply temperature: at 20 C outside none above the
  // minimum, at -10 C outside 15 K above it (the top of the 20-35 C range).
  const double ambient_c = CelsiusFromKelvin(ambient_temperature_k);
  const double supply_c = hp.supply_temperature_min_c + 0.5 * (20.0 - ambient_c);
  return KelvinFromCelsius(
      std::clamp(supply_c, hp.supply_temperature_min_c, hp.supply_temperature_max_c));
}

FallbackDecision FallbackRule(const HouseConfig& house, const FallbackInputs& in) {
  FallbackDecision d;
  const size_t n = house.rooms.size();
  d.valves_open.assign(n, false);
  for (size_t i = 0; i < n && i < in.room_temperature_k.size() && i < in.references_k.size(); ++i) {
    d.valves_open[i] = in.room_temperature_k[i] < in.references_k[i];
    d.heat_demand = d.heat_demand || d.valves_open[i];
  }
  d.supply_temperature_k = HeatingCurveSupplyK(house.heat_pump, in.ambient_temperature_k);
  return d;
}

}  // namespace heatmpc
