#include "core/model/heat_pump_model.h"

#include <cmath>

namespace heatmpc {

StatusOr<double> HeatPumpModel::CarnotCop(double supply_temperature_k,
                                          double ambient_temperature_k) {
  if (!std::isfinite(supply_temperature_k) || !std::isfinite(ambient_temperature_k) ||
      supply_temperature_k <= 0.0) {
    return InvalidArgument("temperatures must be finite and positive in kelvin");
  }
  if (supply_temperature_k <= ambient_temperature_k) {
    return InvalidArgument("supply temperature must be above the ambient temperature");
  }
  return supply_temperature_k / (supply_temperature_k - ambient_temperature_k);
}

double HeatPumpModel::HeatPowerW(double electric_power_w, double carnot_cop) const {
  const double p = electric_power_w;
  return config_.k0_w + (config_.c0_w + config_.c1 * p + config_.c2_per_w * p * p) * carnot_cop;
}

StatusOr<double> HeatPumpModel::ElectricPowerForHeatW(double heat_power_w,
                                                      double carnot_cop) const {
  // c2 COP P_e^2 + c1 COP P_e + (k0 + c0 COP - P_h) = 0; eq. 4.22 takes the "+" root, which
  // for c2 < 0 is the smaller one (the rising branch of the concave curve).
  const double qa = config_.c2_per_w * carnot_cop;
  const double qb = config_.c1 * carnot_cop;
  const double qc = config_.k0_w + config_.c0_w * carnot_cop - heat_power_w;
  if (qa == 0.0) {
    if (qb == 0.0) return InvalidArgument("heat-pump curve does not depend on P_e");
    return -qc / qb;
  }
  const double discriminant = qb * qb - 4.0 * qa * qc;
  if (discriminant < 0.0) {
    return OutOfRange("heat power above the heat pump's curve at these temperatures");
  }
  return (-qb + std::sqrt(discriminant)) / (2.0 * qa);
}

double HeatPumpModel::MinHeatPowerW(double carnot_cop) const {
  return HeatPowerW(config_.electric_power_min_w, carnot_cop);
}

double HeatPumpModel::MaxHeatPowerW(double carnot_cop) const {
  return HeatPowerW(config_.electric_power_max_w, carnot_cop);
}

HeatPumpModel::OperatingPoint HeatPumpModel::Operate(double heat_demand_w,
                                                     double carnot_cop) const {
  OperatingPoint point;
  if (!(heat_demand_w > 0.0)) return point;
  if (heat_demand_w >= MaxHeatPowerW(carnot_cop)) {
    point.regime = Regime::kAtMaximum;
    point.electric_power_w = config_.electric_power_max_w;
  } else {
    StatusOr<double> electric = ElectricPowerForHeatW(heat_demand_w, carnot_cop);
    if (!electric.ok() || *electric < config_.electric_power_min_w) return point;
    point.regime = Regime::kModulating;
    point.electric_power_w = *electric;
  }
  point.heat_power_w = HeatPowerW(point.electric_power_w, carnot_cop);
  point.cop = point.heat_power_w / point.electric_power_w;
  return point;
}

}  // namespace heatmpc
