#include "core/model/measured_power.h"

#include <algorithm>

namespace heatmpc {

double DeliveredHeatPowerW(const HouseConfig& house, double supply_temperature_k,
                           double return_temperature_k, const std::vector<bool>& valves_open) {
  double flow_kg_per_s = 0.0;
  for (size_t i = 0; i < house.rooms.size() && i < valves_open.size(); ++i) {
    if (valves_open[i]) flow_kg_per_s += house.rooms[i].nominal_flow_kg_per_s;
  }
  return std::max(0.0, house.water_specific_heat_j_per_kg_k * flow_kg_per_s *
                           (supply_temperature_k - return_temperature_k));
}

}  // namespace heatmpc
