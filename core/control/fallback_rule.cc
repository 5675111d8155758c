#include "core/control/internal/fallback_rule.h"

namespace heatmpc {

FallbackDecision FallbackRule(const HouseConfig& house, const RuleBasedOptions& curve,
                              const FallbackInputs& in) {
  FallbackDecision d;
  const size_t n = house.rooms.size();
  d.valves_open.assign(n, false);
  double area_m2 = 0.0, reference_k = 0.0, error_k = 0.0;
  for (size_t i = 0; i < n && i < in.room_temperature_k.size() && i < in.references_k.size(); ++i) {
    d.valves_open[i] = in.room_temperature_k[i] < in.references_k[i];
    d.heat_demand = d.heat_demand || d.valves_open[i];
    const double a = house.rooms[i].floor_area_m2;
    area_m2 += a;
    reference_k += a * in.references_k[i];
    error_k += a * (in.references_k[i] - in.room_temperature_k[i]);
  }
  if (area_m2 > 0.0) {
    reference_k /= area_m2;
    error_k /= area_m2;
  }
  d.supply_temperature_k =
      HeatingCurveSupplyK(curve, house.heat_pump, reference_k, in.ambient_temperature_k, error_k);
  return d;
}

}  // namespace heatmpc
