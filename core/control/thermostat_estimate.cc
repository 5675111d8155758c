#include "core/control/thermostat_estimate.h"

#include <algorithm>
#include <memory>

namespace heatmpc {

SteadyThermostatEstimate::SteadyThermostatEstimate(const HouseConfig& house)
    : house_(house),
      curve_(RuleBasedOptions::CommissionedFor(house)),
      heat_pump_(house.heat_pump) {}

double SteadyThermostatEstimate::HeatPowerW(int64_t time_s, double mean_reference_k,
                                            double ambient_k, double solar_intensity) const {
  const SingleZoneConfig& z = house_.single_zone;
  // Steady state of eqs. 4.1-4.2: the heat into the floor equals the loss to the outside
  // less the sun's and the occupants' share.
  return std::max(0.0, z.ambient_conductance_w_per_k * (mean_reference_k - ambient_k) -
                           z.solar_gain_w * std::max(0.0, solar_intensity) -
                           house_.TotalDailyGainW(time_s));
}

double SteadyThermostatEstimate::ElectricPowerW(int64_t time_s, double mean_reference_k,
                                                double ambient_k, double solar_intensity) const {
  const double heat_w = HeatPowerW(time_s, mean_reference_k, ambient_k, solar_intensity);
  if (!(heat_w > 0.0)) return 0.0;
  const double supply_k =
      HeatingCurveSupplyK(curve_, house_.heat_pump, mean_reference_k, ambient_k, 0.0);
  StatusOr<double> cop = HeatPumpModel::CarnotCop(supply_k, ambient_k);
  // Outside warmer than the curve's supply needs no heat pump (and eq. 4.17 does not apply).
  if (!cop.ok()) return 0.0;
  const double min_heat_w = heat_pump_.MinHeatPowerW(*cop);
  const HeatPumpConfig& hp = house_.heat_pump;
  if (heat_w < min_heat_w) {
    // Cycling at the least output for the share of time that delivers the heat.
    return min_heat_w > 0.0 ? hp.electric_power_min_w * heat_w / min_heat_w : 0.0;
  }
  if (heat_w >= heat_pump_.MaxHeatPowerW(*cop)) return hp.electric_power_max_w;
  StatusOr<double> electric_w = heat_pump_.ElectricPowerForHeatW(heat_w, *cop);
  return electric_w.ok() ? std::clamp(*electric_w, hp.electric_power_min_w, hp.electric_power_max_w)
                         : hp.electric_power_max_w;
}

std::function<double(int64_t, double, double, double)> ThermostatElectricPowerFunction(
    const HouseConfig& house) {
  auto estimate = std::make_shared<const SteadyThermostatEstimate>(house);
  return [estimate](int64_t t, double reference_k, double ambient_k, double solar) {
    return estimate->ElectricPowerW(t, reference_k, ambient_k, solar);
  };
}

}  // namespace heatmpc
