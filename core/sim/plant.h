#pragma once
// The plant simulator ("twin") the closed loop runs controllers against. Deliberately NOT
// the controllers' own model (core/model/multizone_model.h), so results are not flattering:
//
// * Structure: the multi-zone RC network of thesis chapter 3, but each floor slab is two
//   nodes: a lower node holding the pipes (lower_slab_fraction of C_f) and an upper
//   surface node, coupled by U_lu = slab_coupling_ratio * U_f; the surface exchanges with
//   the room air through U_fu chosen so that U_lu and U_fu in series equal U_f (same
//   steady state, different dynamics). Pipes heat the lower node:
//   P_i = c q_i b_i (T_sup - T_fl,i)  (eq. 3.17 applied to the pipe layer).
// * Every RC parameter (capacities, conductances, solar gains, floor bias, nominal flows,
//   inner walls) is multiplied by (1 + f u), u ~ U[-1, 1], or by exp(f z), z ~ N(0, 1)
//   (perturbation_distribution), f = parameter_perturbation, drawn from `seed`.
// * Internal gains (occupants, cooking, appliances) enter the room air (internal_gains.h).
// * Heat pump: the supply temperature follows its target with a first-order lag
//   (supply_time_constant_s). The target is the commanded supply temperature, lowered when
//   the heat needed exceeds P_h(P_e,max) and raised when it is below P_h(P_e,min) (eq. 4.18
//   at the current Carnot COP): the compressor cannot modulate below P_e,min, so at low
//   load the supply overshoots; once it is cycling_hysteresis_k above the command the
//   compressor stops (an internal low-load stop, counted as a start when it resumes after
//   internal_min_off_s). After the controller switches the heat pump off it refuses any
//   restart for min_off_time_s (3 h); the refusal is counted. No flow (all valves closed)
//   means no compressor operation.
// * Hardware (docs/simulation.md, "Installation profiles"): when the house's "actuation"
//   section names a profile other than supply_setpoint + relays, the plant executes
//   Setpoints::actuation, not the plain setpoints: a pump on its own heating curve (the
//   section's curve at the true outdoor temperature) that takes an offset
//   (heating_curve_offset, with an enable input), SG-Ready states (1 locked, 2 own curve,
//   3 and 4 curve + boost, clamped into the supply range), or an enable relay (own curve);
//   room thermostats with the section's deadband that open and close their valve from
//   their target and the room temperature they sense (true + the room sensor's bias), or
//   one relay per room. A command the profile needs but did not get is the hardware's idle
//   state: pump disabled (SG-Ready: state 2), relay off, thermostat valve unchanged.
//   Faults for tests (PlantOptions): valves stuck closed, a pump that ignores SG-Ready.
// * Grid limits (SetGridLimits): in a step that overlaps a lock, or a cap below P_e,min,
//   the compressor does not run whatever it is told (the utility's relay); a compressor a
//   lock stops rests min_off_time_s from then. Minutes in a lock in which it was commanded
//   on with open circuits are counted (compressor_blocked_by_lock). Under a cap the compressor is
//   dimmed: P_e,max is the cap, and the supply settles where the circuits take P_h(cap), like at
//   P_e,max (dimmed_by_cap when the cap, not P_e,max, holds it).
// * Exact integration: the state z = [T_fl(N); T_fu(N); T_r(N); E_heat; E_loss] is linear
//   with the valves fixed and the inputs [T_sup; I_s; T_a; gains(N)] held over a step, so
//   each step is z+ = A_d(v) z + B_d(v) w with the zero-order-hold matrix exponential,
//   computed once per valve configuration and cached. E_heat integrates the heat into the
//   slabs and E_loss the transmission loss to ambient, both J, so energy is accounted
//   exactly.
// * Sensors: room temperatures with a fixed per-sensor bias (uniform +-room_sensor_bias_k)
//   and white noise (room_sensor_noise_k); outdoor temperature with noise.
// PV power: pv_area_m2 * pv_efficiency * G, or the scenario's PV series when it has one.
// Grid power is max(0, P_e - P_pv): the heat pump is the only modelled load and surplus PV
// is exported unpaid.
//
// Thread-safety: one thread at a time (Step mutates the state and the cache).

#include <Eigen/Dense>
#include <climits>
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/common/problems.h"
#include "core/common/status.h"
#include "core/house/house.h"
#include "core/model/discretisation.h"
#include "core/model/heat_pump_model.h"
#include "core/signals/signals.h"
#include "core/sim/internal_gains.h"

namespace heatmpc {

// How each RC parameter is perturbed (the campaign's families, docs/comfort-every-room.md).
enum class PerturbationDistribution {
  kUniform,    // times (1 + f u), u ~ U[-1, 1]
  kLognormal,  // times exp(f z), z ~ N(0, 1): heavier tails, never negative (sigma = f)
};

struct PlantOptions {
  uint64_t seed = 1;                    // perturbation, sensor noise and gains
  double parameter_perturbation = 0.1;  // f: each parameter times (1 + f u), u ~ U[-1,1]
  PerturbationDistribution perturbation_distribution = PerturbationDistribution::kUniform;
  double step_s = 60.0;                   // integration step
  double lower_slab_fraction = 0.6;       // share of C_f in the pipe layer
  double slab_coupling_ratio = 4.0;       // U_lu / U_f (> 1)
  double supply_time_constant_s = 600.0;  // first-order lag of the supply temperature
  double cycling_hysteresis_k = 2.0;      // low-load stop this far above the commanded supply
  double internal_min_off_s = 600.0;      // compressor rest after a low-load stop
  double room_sensor_noise_k = 0.1;       // std of white measurement noise
  double room_sensor_bias_k = 0.1;        // half-width of the fixed per-sensor offset
  double outdoor_sensor_noise_k = 0.3;    // std
  bool internal_gains = true;
  InternalGainOptions gains;
  // Fault injection: a valve that stays closed from from_s on, whatever it is told.
  struct StuckValve {
    int room = 0;  // index, house order
    int64_t from_s = 0;
  };
  std::vector<StuckValve> stuck_closed_valves;
  // An SG-Ready pump that ignores its relays: state 2 (own curve) whatever it is told.
  bool ignores_sg_ready = false;

  // Every problem, each naming its field (the option's name) and the rule; empty: valid.
  FieldProblems Validate() const;
};

// The plant's inputs of one step besides the setpoints.
struct PlantEnvironment {
  double outdoor_temperature_k = 0.0;
  double solar_irradiance_w_m2 = 0.0;
  std::optional<double> pv_power_w;  // from a PV series; else from irradiance
};

// What happened over one integration step (powers are step means).
struct PlantStepResult {
  int64_t time_s = 0;  // start of the step
  double step_s = 0.0;
  double heat_w = 0.0;      // into the floor slabs
  double electric_w = 0.0;  // heat-pump compressor
  double pv_w = 0.0;
  double grid_w = 0.0;                // max(0, electric - pv)
  double supply_temperature_k = 0.0;  // at the end of the step
  double loss_w = 0.0;                // transmission to ambient
  double solar_w = 0.0;               // solar gains into the rooms
  double internal_gain_w = 0.0;
  bool heat_pump_enabled = false;  // the controller's on-command as accepted by the plant
  bool compressor_on = false;
  bool compressor_started = false;
  bool low_load_stop = false;    // the compressor stopped on its own: too little load
  bool restart_refused = false;  // commanded on inside the minimum off-time
  bool grid_locked = false;      // the step overlaps a lock (or a cap below P_e,min)
  // Commanded on with open circuits in a locked step: the controller asked for the
  // compressor and the lock kept it off.
  bool compressor_blocked_by_lock = false;
  bool dimmed_by_cap = false;  // held at the grid operator's cap below what was asked
};

class Plant {
 public:
  static StatusOr<Plant> Create(const HouseConfig& house, const PlantOptions& options,
                                int64_t start_time_s, int days);

  // Room air at the references and slabs at the steady state that holds them against
  // the given weather with average internal gains; supply at the lower-slab temperature.
  void InitialiseSteadyState(const std::vector<double>& room_temperatures_k,
                             double outdoor_temperature_k);

  // Advances one step_s holding the setpoints and the environment.
  PlantStepResult Step(const Setpoints& setpoints, const PlantEnvironment& environment);

  // The grid operator's locks and caps the heat pump obeys from now on (absolute intervals).
  void SetGridLimits(std::vector<GridLimitInterval> limits) { grid_limits_ = std::move(limits); }

  // A sensor reading now (noisy); the power fields are the last step's means.
  Measurement Measure(double outdoor_temperature_k, double solar_irradiance_w_m2);

  int64_t time_s() const { return time_s_; }
  int room_count() const { return n_; }
  Eigen::VectorXd room_temperatures_k() const { return z_.segment(2 * n_, n_); }
  Eigen::VectorXd lower_slab_temperatures_k() const { return z_.head(n_); }
  Eigen::VectorXd upper_slab_temperatures_k() const { return z_.segment(n_, n_); }
  double supply_temperature_k() const { return supply_k_; }
  // Thermal energy stored in slabs and air relative to 0 K, J (for energy balance tests).
  double StoredEnergyJ() const;
  const std::vector<double>& area_weights() const { return area_weights_; }
  const HouseConfig& perturbed_house() const { return perturbed_; }
  size_t cached_configurations() const { return cache_.size(); }

 private:
  Plant(const HouseConfig& house, const PlantOptions& options, int64_t start_time_s, int days);
  const DiscreteLinearSystem& SystemFor(uint32_t valve_mask);
  // Supply temperature at which the open circuits absorb the heat pump's output at
  // electric_power_w; h_total = sum c q b, floor_k = flow-weighted lower-slab temperature.
  // What the hardware does with the setpoints: the pump's on/off and supply target, and
  // the valves (the profile's commands when executes_actuation_, else the plain setpoints).
  void ExecuteCommands(const Setpoints& sp, double outdoor_k, bool* heat_pump_on,
                       double* supply_command_k, std::vector<bool>* valves_open);
  double EquilibriumSupplyK(double electric_power_w, double h_total, double floor_k,
                            double ambient_k, double lo_k, double hi_k) const;

  HouseConfig perturbed_;
  PlantOptions options_;
  HeatPumpModel heat_pump_;
  InternalGains gains_;
  int n_ = 0;
  int64_t time_s_ = 0;
  Eigen::VectorXd capacity_lower_, capacity_upper_, capacity_room_;
  Eigen::VectorXd pipe_conductance_;  // c q-bar b per room, W/K when open
  Eigen::MatrixXd a_base_;            // continuous, valves closed, (3N+2)^2
  Eigen::MatrixXd b_base_;            // continuous, (3N+2) x (N+3)
  std::map<uint32_t, DiscreteLinearSystem> cache_;
  std::vector<double> area_weights_;
  std::vector<double> sensor_bias_k_;
  std::mt19937_64 noise_rng_;
  Eigen::VectorXd z_;
  double supply_k_ = 0.0;
  bool enabled_ = false;
  bool compressor_on_ = false;
  int64_t lockout_until_s_ = INT64_MIN;
  int64_t internal_off_until_s_ = INT64_MIN;
  PlantStepResult last_;
  double last_flow_kg_per_s_ = 0.0;
  std::vector<bool> last_valves_;
  bool executes_actuation_ = false;
  std::vector<bool> thermostat_open_;  // the room thermostats' hysteresis state
  std::vector<GridLimitInterval> grid_limits_;
};

}  // namespace heatmpc
