#pragma once
// Powers derived from what a house measures, used for history, charts and the KPIs (not
// by the controllers' models).
//
// Thread-safety: free functions.

#include <vector>

#include "core/house/house.h"

namespace heatmpc {

// Heat the floor circuits deliver (eq. 7.3 per circuit): c * sum of the nominal flows of the
// circuits reported open * (T_supply - T_return), at least 0, W. valves_open has one entry
// per room in house order (missing entries count as closed).
double DeliveredHeatPowerW(const HouseConfig& house, double supply_temperature_k,
                           double return_temperature_k, const std::vector<bool>& valves_open);

// Power bought from the grid (eq. 9.28): max(P_e - P_pv, 0), W; PV beyond the heat pump's
// draw is exported unpaid.
inline double GridPowerW(double electric_power_w, double pv_power_w) {
  return electric_power_w > pv_power_w ? electric_power_w - pv_power_w : 0.0;
}

}  // namespace heatmpc
