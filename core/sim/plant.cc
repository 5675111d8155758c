#include "core/sim/plant.h"

#include <algorithm>
#include <cmath>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/control/actuation.h"
#include "core/control/grid_limits.h"

namespace heatmpc {
namespace {

// Inputs w = [T_sup; I_s; T_a; gains(N)].
constexpr int kSupplyInput = 0;
constexpr int kSolarInput = 1;
constexpr int kAmbientInput = 2;
constexpr int kFirstGainInput = 3;

HouseConfig Perturb(const HouseConfig& house, double f, PerturbationDistribution distribution,
                    uint64_t seed) {
  HouseConfig p = house;
  std::mt19937_64 rng(seed * 0x2545F4914F6CDD1DULL + 17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> z(0.0, 1.0);
  auto scale = [&](double value) {
    return distribution == PerturbationDistribution::kLognormal ? value * std::exp(f * z(rng))
                                                                : value * (1.0 + f * u(rng));
  };
  for (RoomConfig& r : p.rooms) {
    r.floor_capacity_j_per_k = scale(r.floor_capacity_j_per_k);
    r.air_capacity_j_per_k = scale(r.air_capacity_j_per_k);
    r.solar_gain_w = scale(r.solar_gain_w);
    r.floor_conductance_w_per_k = scale(r.floor_conductance_w_per_k);
    r.ambient_conductance_w_per_k = scale(r.ambient_conductance_w_per_k);
    r.floor_bias = std::min(1.0, scale(r.floor_bias));
    r.nominal_flow_kg_per_s = scale(r.nominal_flow_kg_per_s);
  }
  for (InnerWallConfig& w : p.inner_walls) w.conductance_w_per_k = scale(w.conductance_w_per_k);
  return p;
}

}  // namespace

FieldProblems PlantOptions::Validate() const {
  FieldProblems problems;
  if (!(parameter_perturbation >= 0.0 && parameter_perturbation < 0.9))
    problems.push_back({"parameter_perturbation", "must be in [0, 0.9)"});
  if (!(step_s > 0.0 && step_s <= 900.0)) problems.push_back({"step_s", "must be in (0, 900]"});
  if (!(lower_slab_fraction > 0.05 && lower_slab_fraction < 0.95))
    problems.push_back({"lower_slab_fraction", "must be in (0.05, 0.95)"});
  if (!(slab_coupling_ratio > 1.0)) problems.push_back({"slab_coupling_ratio", "must be > 1"});
  if (!(supply_time_constant_s > 0.0))
    problems.push_back({"supply_time_constant_s", "must be > 0"});
  if (!(cycling_hysteresis_k > 0.0)) problems.push_back({"cycling_hysteresis_k", "must be > 0"});
  if (!(internal_min_off_s >= 0.0)) problems.push_back({"internal_min_off_s", "must be >= 0"});
  if (!(room_sensor_noise_k >= 0.0) || !(room_sensor_bias_k >= 0.0) ||
      !(outdoor_sensor_noise_k >= 0.0))
    problems.push_back(
        {"room_sensor_noise_k, room_sensor_bias_k, outdoor_sensor_noise_k", "must be >= 0"});
  for (const StuckValve& v : stuck_closed_valves) {
    if (v.room < 0 || v.room > 30)
      problems.push_back({"stuck_closed_valves", "room index out of range (0-30)"});
  }
  return problems;
}

Plant::Plant(const HouseConfig& house, const PlantOptions& options, int64_t start_time_s, int days)
    : perturbed_(Perturb(house, options.parameter_perturbation, options.perturbation_distribution,
                         options.seed)),
      options_(options),
      heat_pump_(house.heat_pump),
      gains_(house, options.gains, options.seed, start_time_s, days),
      n_(static_cast<int>(house.rooms.size())),
      time_s_(start_time_s),
      noise_rng_(options.seed * 0x9E3779B97F4A7C15ULL + 3) {}

StatusOr<Plant> Plant::Create(const HouseConfig& house, const PlantOptions& options,
                              int64_t start_time_s, int days) {
  if (Status s = ProblemsStatus("plant options", options.Validate()); !s.ok()) return s;
  if (FieldProblems problems = ValidateHouse(house); !problems.empty()) {
    return InvalidArgument("invalid house for the plant: " + problems.front().path + ": " +
                           problems.front().message);
  }
  if (house.rooms.size() > 31) return InvalidArgument("the plant supports at most 31 rooms");
  Plant plant(house, options, start_time_s, days);
  const int n = plant.n_;
  const HouseConfig& h = plant.perturbed_;
  const double c = h.water_specific_heat_j_per_kg_k;
  plant.capacity_lower_.resize(n);
  plant.capacity_upper_.resize(n);
  plant.capacity_room_.resize(n);
  plant.pipe_conductance_.resize(n);
  const int states = 3 * n + 2;
  const int eh = 3 * n, el = 3 * n + 1;
  plant.a_base_ = Eigen::MatrixXd::Zero(states, states);
  plant.b_base_ = Eigen::MatrixXd::Zero(states, n + 3);
  const double total_area = house.TotalFloorAreaM2();
  std::uniform_real_distribution<double> bias(-options.room_sensor_bias_k,
                                              options.room_sensor_bias_k);
  for (int i = 0; i < n; ++i) {
    const RoomConfig& r = h.rooms[i];
    const double cl = options.lower_slab_fraction * r.floor_capacity_j_per_k;
    const double cu = (1.0 - options.lower_slab_fraction) * r.floor_capacity_j_per_k;
    const double cr = r.air_capacity_j_per_k;
    const double u_lu = options.slab_coupling_ratio * r.floor_conductance_w_per_k;
    // Series of U_lu and U_fu equals U_f: 1/U_f = 1/U_lu + 1/U_fu.
    const double u_fu = 1.0 / (1.0 / r.floor_conductance_w_per_k - 1.0 / u_lu);
    plant.capacity_lower_(i) = cl;
    plant.capacity_upper_(i) = cu;
    plant.capacity_room_(i) = cr;
    plant.pipe_conductance_(i) = c * r.nominal_flow_kg_per_s * r.floor_bias;
    const int L = i, U = n + i, R = 2 * n + i;
    auto& a = plant.a_base_;
    auto& b = plant.b_base_;
    a(L, L) = -u_lu / cl;
    a(L, U) = u_lu / cl;
    a(U, L) = u_lu / cu;
    a(U, U) = -(u_lu + u_fu) / cu;
    a(U, R) = u_fu / cu;
    a(R, U) = u_fu / cr;
    a(R, R) = -(u_fu + r.ambient_conductance_w_per_k) / cr;
    b(R, kSolarInput) = r.solar_gain_w / cr;
    b(R, kAmbientInput) = r.ambient_conductance_w_per_k / cr;
    b(R, kFirstGainInput + i) = 1.0 / cr;
    a(el, R) = r.ambient_conductance_w_per_k;
    b(el, kAmbientInput) -= r.ambient_conductance_w_per_k;
    plant.area_weights_.push_back(house.rooms[i].floor_area_m2 / total_area);
    plant.sensor_bias_k_.push_back(bias(plant.noise_rng_));
  }
  for (const InnerWallConfig& w : h.inner_walls) {
    const int i = h.RoomIndex(w.room_a), j = h.RoomIndex(w.room_b);
    const int ri = 2 * n + i, rj = 2 * n + j;
    const double u = w.conductance_w_per_k;
    plant.a_base_(ri, rj) += u / plant.capacity_room_(i);
    plant.a_base_(ri, ri) -= u / plant.capacity_room_(i);
    plant.a_base_(rj, ri) += u / plant.capacity_room_(j);
    plant.a_base_(rj, rj) -= u / plant.capacity_room_(j);
  }
  (void)eh;
  plant.z_ = Eigen::VectorXd::Zero(states);
  plant.InitialiseSteadyState(
      std::vector<double>(n, KelvinFromCelsius(house.comfort.default_reference_c)),
      KelvinFromCelsius(0.0));
  plant.last_valves_.assign(n, false);
  plant.thermostat_open_.assign(n, false);
  plant.executes_actuation_ = house.actuation.HasInstallationProfile();
  return plant;
}

void Plant::InitialiseSteadyState(const std::vector<double>& room_k, double outdoor_k) {
  const int n = n_;
  // Mean internal gains over the first day.
  std::vector<double> mean_gain(n, 0.0);
  if (options_.internal_gains) {
    for (int k = 0; k < 96; ++k) {
      const std::vector<double> g = gains_.GainsW(time_s_ + k * 900);
      for (int i = 0; i < n; ++i) mean_gain[i] += g[i] / 96.0;
    }
  }
  for (int i = 0; i < n; ++i) {
    const RoomConfig& r = perturbed_.rooms[i];
    double walls_in_w = 0.0;
    for (const InnerWallConfig& w : perturbed_.inner_walls) {
      const int a = perturbed_.RoomIndex(w.room_a), b = perturbed_.RoomIndex(w.room_b);
      if (a == i) walls_in_w += w.conductance_w_per_k * (room_k[b] - room_k[i]);
      if (b == i) walls_in_w += w.conductance_w_per_k * (room_k[a] - room_k[i]);
    }
    const double need_w = std::max(
        0.0, r.ambient_conductance_w_per_k * (room_k[i] - outdoor_k) - walls_in_w - mean_gain[i]);
    const double u_lu = options_.slab_coupling_ratio * r.floor_conductance_w_per_k;
    const double u_fu = 1.0 / (1.0 / r.floor_conductance_w_per_k - 1.0 / u_lu);
    z_(2 * n + i) = room_k[i];
    z_(n + i) = room_k[i] + need_w / u_fu;
    z_(i) = z_(n + i) + need_w / u_lu;
  }
  supply_k_ = z_.head(n).mean();
}

const DiscreteLinearSystem& Plant::SystemFor(uint32_t mask) {
  auto found = cache_.find(mask);
  if (found != cache_.end()) return found->second;
  Eigen::MatrixXd a = a_base_;
  Eigen::MatrixXd b = b_base_;
  const int eh = 3 * n_;
  for (int i = 0; i < n_; ++i) {
    if (!(mask & (1u << i))) continue;
    const double hc = pipe_conductance_(i);
    a(i, i) -= hc / capacity_lower_(i);
    b(i, kSupplyInput) += hc / capacity_lower_(i);
    a(eh, i) -= hc;
    b(eh, kSupplyInput) += hc;
  }
  return cache_.emplace(mask, DiscretiseZeroOrderHold(a, b, options_.step_s)).first->second;
}

double Plant::EquilibriumSupplyK(double electric_power_w, double h_total, double floor_k,
                                 double ambient_k, double lo_k, double hi_k) const {
  auto excess = [&](double supply_k) {
    const double cop = supply_k / std::max(supply_k - ambient_k, 1.0);
    return h_total * (supply_k - floor_k) - heat_pump_.HeatPowerW(electric_power_w, cop);
  };
  if (excess(lo_k) >= 0.0) return lo_k;
  if (excess(hi_k) <= 0.0) return hi_k;
  for (int k = 0; k < 50; ++k) {
    const double mid = 0.5 * (lo_k + hi_k);
    (excess(mid) > 0.0 ? hi_k : lo_k) = mid;
  }
  return 0.5 * (lo_k + hi_k);
}

void Plant::ExecuteCommands(const Setpoints& sp, double outdoor_k, bool* on, double* supply_k,
                            std::vector<bool>* open) {
  open->assign(n_, false);
  const ActuationConfig& a = perturbed_.actuation;
  const ActuationCommands& c = sp.actuation;
  if (!executes_actuation_) {
    *on = sp.heat_pump_on;
    *supply_k = sp.supply_temperature_k;
    for (int i = 0; i < n_ && i < static_cast<int>(sp.valves_open.size()); ++i) {
      (*open)[i] = sp.valves_open[i];
    }
  } else {
    const double curve_k =
        KelvinFromCelsius(HeatingCurveSupplyC(a.heating_curve, CelsiusFromKelvin(outdoor_k)));
    switch (a.heat_pump) {
      case HeatPumpActuation::kSupplySetpoint:
        *on = c.heat_pump_enable.value_or(false);
        *supply_k = c.supply_setpoint_k.value_or(
            KelvinFromCelsius(perturbed_.heat_pump.supply_temperature_min_c));
        break;
      case HeatPumpActuation::kHeatingCurveOffset:
        *on = c.heat_pump_enable.value_or(false);
        *supply_k = curve_k + c.curve_offset_k.value_or(0.0);
        break;
      case HeatPumpActuation::kSgReady: {
        const int state = options_.ignores_sg_ready ? 2 : c.sg_ready_state.value_or(2);
        *on = state != 1;
        *supply_k = state == 1 ? curve_k : SgReadySupplyK(perturbed_, state, outdoor_k);
        break;
      }
      case HeatPumpActuation::kEnableRelay:
        *on = c.heat_pump_enable.value_or(false);
        *supply_k = curve_k;
        break;
    }
    if (a.valves == ValveActuation::kRelays) {
      for (int i = 0; i < n_ && i < static_cast<int>(c.relay_on.size()); ++i) {
        (*open)[i] = c.relay_on[i];
      }
    } else {
      // The thermostat senses its room (with the room sensor's bias) and keeps its state
      // inside target +- deadband / 2.
      const double half_k = 0.5 * a.room_thermostats.deadband_k;
      for (int i = 0; i < n_; ++i) {
        if (i < static_cast<int>(c.thermostat_target_k.size())) {
          const double sensed_k = z_(2 * n_ + i) + sensor_bias_k_[i];
          const double target_k = c.thermostat_target_k[i];
          if (sensed_k < target_k - half_k) thermostat_open_[i] = true;
          if (sensed_k > target_k + half_k) thermostat_open_[i] = false;
        }
        (*open)[i] = thermostat_open_[i];
      }
    }
  }
  for (const PlantOptions::StuckValve& v : options_.stuck_closed_valves) {
    if (v.room < n_ && time_s_ >= v.from_s) (*open)[v.room] = false;
  }
}

PlantStepResult Plant::Step(const Setpoints& sp, const PlantEnvironment& env) {
  const double dt = options_.step_s;
  const HeatPumpConfig& hp = heat_pump_.config();
  PlantStepResult result;
  result.time_s = time_s_;
  result.step_s = dt;
  bool command_on = false;
  double command_supply_k = 0.0;
  std::vector<bool> command_open;
  ExecuteCommands(sp, env.outdoor_temperature_k, &command_on, &command_supply_k, &command_open);

  // The controller's on/off command, with the restart refusal inside the minimum off-time.
  if (command_on && !enabled_) {
    if (time_s_ < lockout_until_s_) {
      result.restart_refused = true;
    } else {
      enabled_ = true;
    }
  } else if (!command_on && enabled_) {
    enabled_ = false;
    lockout_until_s_ = time_s_ + static_cast<int64_t>(hp.min_off_time_s);
  }

  uint32_t mask = 0;
  double h_total = 0.0, h_floor = 0.0, flow_kg_per_s = 0.0;
  for (int i = 0; i < n_; ++i) {
    const bool open = command_open[i];
    last_valves_[i] = open;
    if (!open) continue;
    mask |= 1u << i;
    h_total += pipe_conductance_(i);
    h_floor += pipe_conductance_(i) * z_(i);
    flow_kg_per_s += perturbed_.rooms[i].nominal_flow_kg_per_s;
  }
  const double floor_k = h_total > 0.0 ? h_floor / h_total : z_.head(n_).mean();
  const double ambient_k = env.outdoor_temperature_k;
  // Grid limits over this step: a lock (or a cap below P_e,min) keeps the compressor off;
  // a cap lowers its electric maximum.
  double electric_max_w = hp.electric_power_max_w;
  if (!grid_limits_.empty()) {
    const int64_t end_s = time_s_ + static_cast<int64_t>(dt);
    const double cap_w = ElectricCapOverlapping(grid_limits_, time_s_, end_s).electric_power_max_w;
    result.grid_locked = LockOverlapping(grid_limits_, time_s_, end_s).has_value() ||
                         cap_w < hp.electric_power_min_w;
    electric_max_w = std::min(electric_max_w, cap_w);
  }
  const bool could_run =
      enabled_ && h_total > 0.0 && time_s_ >= internal_off_until_s_ && time_s_ >= lockout_until_s_;
  const bool run = could_run && !result.grid_locked;
  result.compressor_blocked_by_lock = enabled_ && h_total > 0.0 && result.grid_locked;
  if (result.grid_locked && compressor_on_) {
    // The lock stopped a running compressor: it rests its minimum off-time from now.
    lockout_until_s_ = time_s_ + static_cast<int64_t>(hp.min_off_time_s);
  }
  result.compressor_started = run && !compressor_on_;

  const double commanded_k =
      std::clamp(command_supply_k, KelvinFromCelsius(hp.supply_temperature_min_c),
                 KelvinFromCelsius(hp.supply_temperature_max_c));
  double supply_in_k = floor_k;  // circulating water without the compressor carries no heat
  double supply_end_k = h_total > 0.0 ? floor_k : supply_k_;
  if (run) {
    double goal_k = commanded_k;
    const double cop = commanded_k / std::max(commanded_k - ambient_k, 1.0);
    const double need_w = h_total * (commanded_k - floor_k);
    if (need_w > heat_pump_.HeatPowerW(electric_max_w, cop)) {
      result.dimmed_by_cap = electric_max_w < hp.electric_power_max_w;
      goal_k =
          EquilibriumSupplyK(electric_max_w, h_total, floor_k, ambient_k, floor_k, commanded_k);
    } else if (need_w < heat_pump_.MinHeatPowerW(cop)) {
      goal_k = EquilibriumSupplyK(hp.electric_power_min_w, h_total, floor_k, ambient_k, commanded_k,
                                  commanded_k + 40.0);
    }
    const double start_k = result.compressor_started ? floor_k : supply_k_;
    const double tau = options_.supply_time_constant_s;
    const double decay = std::exp(-dt / tau);
    supply_end_k = goal_k + (start_k - goal_k) * decay;
    supply_in_k = goal_k + (start_k - goal_k) * tau / dt * (1.0 - decay);
  }

  Eigen::VectorXd w(n_ + 3);
  w(kSupplyInput) = supply_in_k;
  w(kSolarInput) = env.solar_irradiance_w_m2 / perturbed_.solar.irradiance_full_scale_w_m2;
  w(kAmbientInput) = ambient_k;
  std::vector<double> gains =
      options_.internal_gains ? gains_.GainsW(time_s_) : std::vector<double>(n_, 0.0);
  double gain_total = 0.0, solar_total = 0.0;
  for (int i = 0; i < n_; ++i) {
    w(kFirstGainInput + i) = gains[i];
    gain_total += gains[i];
    solar_total += perturbed_.rooms[i].solar_gain_w * w(kSolarInput);
  }
  const DiscreteLinearSystem& system = SystemFor(mask);
  const Eigen::VectorXd next = system.a_d * z_ + system.b_d * w;
  result.heat_w = (next(3 * n_) - z_(3 * n_)) / dt;
  result.loss_w = (next(3 * n_ + 1) - z_(3 * n_ + 1)) / dt;
  result.solar_w = solar_total;
  result.internal_gain_w = gain_total;
  z_ = next;

  if (run) {
    const double cop = supply_in_k / std::max(supply_in_k - ambient_k, 1.0);
    double electric_w = hp.electric_power_min_w;
    if (result.heat_w > 0.0) {
      StatusOr<double> pe = heat_pump_.ElectricPowerForHeatW(result.heat_w, cop);
      electric_w = pe.ok() ? *pe : electric_max_w;
    }
    result.electric_w = std::clamp(electric_w, hp.electric_power_min_w, electric_max_w);
    compressor_on_ = true;
    if (supply_end_k > commanded_k + options_.cycling_hysteresis_k) {
      // Low-load stop: the compressor rests, the controller's command stays on.
      compressor_on_ = false;
      result.low_load_stop = true;
      internal_off_until_s_ = time_s_ + static_cast<int64_t>(dt + options_.internal_min_off_s);
    }
  } else {
    compressor_on_ = false;
  }
  supply_k_ = supply_end_k;
  result.compressor_on = run;
  result.heat_pump_enabled = enabled_;
  result.supply_temperature_k = supply_k_;
  result.pv_w = env.pv_power_w.value_or(perturbed_.solar.pv_area_m2 *
                                        perturbed_.solar.pv_efficiency * env.solar_irradiance_w_m2);
  result.grid_w = std::max(0.0, result.electric_w - result.pv_w);
  last_ = result;
  last_flow_kg_per_s_ = flow_kg_per_s;
  time_s_ += static_cast<int64_t>(dt);
  return result;
}

Measurement Plant::Measure(double outdoor_k, double irradiance_w_m2) {
  std::normal_distribution<double> room_noise(0.0, options_.room_sensor_noise_k);
  std::normal_distribution<double> outdoor_noise(0.0, options_.outdoor_sensor_noise_k);
  std::normal_distribution<double> supply_noise(0.0, 0.1);
  Measurement m;
  m.time_s = time_s_;
  for (int i = 0; i < n_; ++i) {
    m.room_temperature_k.push_back(z_(2 * n_ + i) + sensor_bias_k_[i] + room_noise(noise_rng_));
    m.valves_open.push_back(last_valves_[i]);
  }
  m.outdoor_temperature_k = outdoor_k + outdoor_noise(noise_rng_);
  m.solar_irradiance_w_m2 = irradiance_w_m2;
  m.supply_temperature_k = supply_k_ + supply_noise(noise_rng_);
  if (last_flow_kg_per_s_ > 0.0) {
    m.return_temperature_k =
        *m.supply_temperature_k -
        last_.heat_w / (perturbed_.water_specific_heat_j_per_kg_k * last_flow_kg_per_s_);
  }
  m.heat_pump_electric_power_w = last_.electric_w;
  m.pv_power_w = last_.pv_w;
  return m;
}

double Plant::StoredEnergyJ() const {
  return capacity_lower_.dot(z_.head(n_)) + capacity_upper_.dot(z_.segment(n_, n_)) +
         capacity_room_.dot(z_.segment(2 * n_, n_));
}

}  // namespace heatmpc
