#pragma once
// What the commissioned thermostat (rule_based_controller.h) would have drawn, estimated
// from the house file alone, for the money figures of past days (GET .../kpis
// `thermostat_estimate`, the dashboard's savings; docs/kpis.md, "The thermostat estimate").
//
// In steady state the single-zone model (eqs. 4.1-4.2 with both derivatives zero) needs
//   P_h = U_a (T_ref - T_a) - s I_s - P_gains
// to hold the area-weighted mean reference T_ref (eq. 4.10); P_gains are the house's learnt
// daily gains at that hour (HouseConfig::TotalDailyGainW). The heat pump delivers it at the
// Carnot COP (eq. 4.17) of the commissioned heating curve's supply at T_a (HeatingCurveSupply
// K with no room error), its electricity the smaller root of eq. 4.18 (eq. 4.22); below its
// least output it cycles at P_e,min for the share of time P_h / P_h,min, above its greatest
// it runs at P_e,max. The same rule as the flex MPC's `baseline_estimate` for the plan
// ahead (EstimateSteadyThermostat), but on the heating curve's supply rather than the one
// measured when the plan was solved.
//
// What it leaves out: a thermostat's hysteresis and the slab's storage (a steady state
// has neither), heat the house file does not know (the EKF's heat disturbances), and a
// thermostat's tendency to overshoot: docs/kpis.md gives its error against the simulated
// thermostat on plants that are not the model.
//
// Thread-safety: immutable after construction; share freely.

#include <cstdint>
#include <functional>

#include "core/control/rule_based_controller.h"
#include "core/house/house.h"
#include "core/model/heat_pump_model.h"

namespace heatmpc {

class SteadyThermostatEstimate {
 public:
  explicit SteadyThermostatEstimate(const HouseConfig& house);

  // The mean electric power over an interval starting at time_s (for the daily gains'
  // hour), W. mean_reference_k and ambient_k in K; solar_intensity = G / full scale.
  double ElectricPowerW(int64_t time_s, double mean_reference_k, double ambient_k,
                        double solar_intensity) const;
  // The heat it would deliver, W (>= 0).
  double HeatPowerW(int64_t time_s, double mean_reference_k, double ambient_k,
                    double solar_intensity) const;

 private:
  HouseConfig house_;
  RuleBasedOptions curve_;
  HeatPumpModel heat_pump_;
};

// The estimate's ElectricPowerW as a function (KpiOptions::thermostat_electric_w takes one):
// it holds its own estimate of the house.
std::function<double(int64_t, double, double, double)> ThermostatElectricPowerFunction(
    const HouseConfig& house);

}  // namespace heatmpc
