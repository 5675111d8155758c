#pragma once
// Heat-pump model of the thesis (section 4.3, Table 4.2):
//   COP_carnot = T_out / (T_out - T_a)                              (eq. 4.17)
//   P_h = k0 + (c0 + c1 P_e + c2 P_e^2) COP_carnot                  (eq. 4.18)
// and its inverse, the smaller root of that quadratic in P_e (eq. 4.22). Temperatures in K,
// powers in W. The heat pump runs only for P_e in [P_e,min, P_e,max] (eq. 4.19); below the
// minimum it is off.
//
// Thread-safety: immutable; share freely.

#include "core/common/status.h"
#include "core/house/house.h"

namespace heatmpc {

class HeatPumpModel {
 public:
  explicit HeatPumpModel(const HeatPumpConfig& config) : config_(config) {}
  const HeatPumpConfig& config() const { return config_; }

  // eq. 4.17. Requires supply above ambient; otherwise returns an error (the Carnot COP is
  // unbounded or negative and the model does not apply).
  static StatusOr<double> CarnotCop(double supply_temperature_k, double ambient_temperature_k);

  // eq. 4.18 at any P_e (no range check).
  double HeatPowerW(double electric_power_w, double carnot_cop) const;

  // eq. 4.22: the P_e that delivers heat_power_w at the given Carnot COP, without range
  // limits. Fails when heat_power_w lies above the curve's maximum.
  StatusOr<double> ElectricPowerForHeatW(double heat_power_w, double carnot_cop) const;

  // Heat power range at these conditions: P_h(P_e,min) .. P_h(P_e,max), W.
  double MinHeatPowerW(double carnot_cop) const;
  double MaxHeatPowerW(double carnot_cop) const;

  enum class Regime { kOff, kModulating, kAtMaximum };
  struct OperatingPoint {
    Regime regime = Regime::kOff;
    double electric_power_w = 0.0;
    double heat_power_w = 0.0;
    double cop = 0.0;  // heat / electric; 0 when off
  };
  // What the heat pump does when asked for heat_demand_w (section 4.3.3): a demand needing
  // less than P_e,min is off (0 W), one needing more than P_e,max runs at the maximum.
  OperatingPoint Operate(double heat_demand_w, double carnot_cop) const;

 private:
  HeatPumpConfig config_;
};

}  // namespace heatmpc
