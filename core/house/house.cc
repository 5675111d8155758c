#include "core/house/house.h"

#include <cmath>
#include <set>
#include <string>

#include "core/house/actuation_rules.h"

namespace heatmpc {

int DailyGainHour(int64_t time_s) {
  const int64_t in_day = ((time_s % 86400) + 86400) % 86400;
  return static_cast<int>(in_day / 3600);
}

double HouseConfig::TotalDailyGainW(int64_t time_s) const {
  const int hour = DailyGainHour(time_s);
  double total = 0.0;
  for (const RoomConfig& r : rooms) {
    if (static_cast<int>(r.daily_gains_w.size()) == kDailyGainHours) total += r.daily_gains_w[hour];
  }
  return total;
}

bool HouseConfig::HasDailyGains() const {
  for (const RoomConfig& r : rooms) {
    if (!r.daily_gains_w.empty()) return true;
  }
  return false;
}

int HouseConfig::RoomIndex(const std::string& room_id) const {
  for (size_t i = 0; i < rooms.size(); ++i) {
    if (rooms[i].id == room_id) return static_cast<int>(i);
  }
  return -1;
}

double HouseConfig::TotalFloorAreaM2() const {
  double total_m2 = 0.0;
  for (const RoomConfig& room : rooms) total_m2 += room.floor_area_m2;
  return total_m2;
}

namespace {

class Checker {
 public:
  explicit Checker(FieldProblems* problems) : problems_(problems) {}

  void Fail(const std::string& path, const std::string& message) {
    problems_->push_back({path, message});
  }
  // Finite and strictly positive.
  void Positive(const std::string& path, double value) {
    if (!std::isfinite(value) || value <= 0.0) Fail(path, "must be a finite number > 0");
  }
  void NonNegative(const std::string& path, double value) {
    if (!std::isfinite(value) || value < 0.0) Fail(path, "must be a finite number >= 0");
  }
  void InRange(const std::string& path, double value, double lo, double hi) {
    if (!std::isfinite(value) || value < lo || value > hi) {
      Fail(path, "must be between " + Format(lo) + " and " + Format(hi));
    }
  }
  void Finite(const std::string& path, double value) {
    if (!std::isfinite(value)) Fail(path, "must be a finite number");
  }
  void Less(const std::string& path, double lo, double hi, const std::string& what) {
    if (!(lo < hi)) Fail(path, "must be less than " + what);
  }

 private:
  static std::string Format(double v) {
    std::string s = std::to_string(v);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }
  FieldProblems* problems_;
};

void CheckEstimator(Checker& c, const std::string& p, const EstimatorConfig& e) {
  c.InRange(p + "/sample_time_s", e.sample_time_s, 1.0, 86400.0);
  c.InRange(p + "/initial_temperature_c", e.initial_temperature_c, -50.0, 60.0);
  c.Positive(p + "/initial_variance_k2", e.initial_variance_k2);
  c.Positive(p + "/floor_process_variance_k2", e.floor_process_variance_k2);
  c.Positive(p + "/room_process_variance_k2", e.room_process_variance_k2);
  c.Positive(p + "/measurement_variance_k2", e.measurement_variance_k2);
  c.InRange(p + "/heat_disturbance_variance_w2", e.heat_disturbance_variance_w2, 0.0, 1.0e8);
  c.InRange(p + "/initial_heat_disturbance_variance_w2", e.initial_heat_disturbance_variance_w2,
            1.0, 1.0e10);
}

}  // namespace

UpperLayer ResolvedUpperLayer(const HouseConfig& house) {
  if (house.flex_mpc.upper_layer != UpperLayer::kAuto) return house.flex_mpc.upper_layer;
  switch (house.actuation.heat_pump) {
    case HeatPumpActuation::kSgReady:
    case HeatPumpActuation::kEnableRelay:
      return UpperLayer::kPerRoom;
    case HeatPumpActuation::kSupplySetpoint:
    case HeatPumpActuation::kHeatingCurveOffset:
      break;
  }
  return UpperLayer::kSingleZone;
}

FieldProblems ValidateHouse(const HouseConfig& h) {
  FieldProblems problems;
  Checker c(&problems);
  if (h.id.empty()) c.Fail("/id", "must be a non-empty string");
  c.InRange("/water_specific_heat_j_per_kg_k", h.water_specific_heat_j_per_kg_k, 1000.0, 10000.0);
  if (h.rooms.empty()) c.Fail("/rooms", "must list at least one room");

  std::set<std::string> room_ids;
  for (size_t i = 0; i < h.rooms.size(); ++i) {
    const RoomConfig& r = h.rooms[i];
    const std::string p = "/rooms/" + std::to_string(i);
    if (r.id.empty()) c.Fail(p + "/id", "must be a non-empty string");
    if (!room_ids.insert(r.id).second) c.Fail(p + "/id", "duplicate room id '" + r.id + "'");
    c.InRange(p + "/floor", r.floor, -5, 100);
    c.Positive(p + "/floor_area_m2", r.floor_area_m2);
    c.InRange(p + "/circuits", r.circuits, 1, 100);
    c.Positive(p + "/nominal_flow_kg_per_s", r.nominal_flow_kg_per_s);
    c.Positive(p + "/floor_capacity_j_per_k", r.floor_capacity_j_per_k);
    c.Positive(p + "/air_capacity_j_per_k", r.air_capacity_j_per_k);
    c.NonNegative(p + "/solar_gain_w", r.solar_gain_w);
    c.Positive(p + "/floor_conductance_w_per_k", r.floor_conductance_w_per_k);
    c.NonNegative(p + "/ambient_conductance_w_per_k", r.ambient_conductance_w_per_k);
    // b scales the water-to-floor transfer; it is a fraction of the supply-floor difference.
    c.InRange(p + "/floor_bias", r.floor_bias, 1e-6, 1.0);
    c.InRange(p + "/return_factor", r.return_factor, 0.5, 1.5);
    if (!r.daily_gains_w.empty() && r.daily_gains_w.size() != kDailyGainHours) {
      c.Fail(p + "/daily_gains_w", "must hold 24 values (one per UTC hour) or none");
    }
    for (size_t k = 0; k < r.daily_gains_w.size(); ++k) {
      // Effective gains may be negative (the other parameters hold the mean), but never
      // more than a large house's heating.
      c.InRange(p + "/daily_gains_w/" + std::to_string(k), r.daily_gains_w[k], -10000.0, 10000.0);
    }
  }

  std::set<int> wall_ids;
  std::set<std::pair<std::string, std::string>> wall_pairs;
  for (size_t i = 0; i < h.inner_walls.size(); ++i) {
    const InnerWallConfig& w = h.inner_walls[i];
    const std::string p = "/inner_walls/" + std::to_string(i);
    if (!wall_ids.insert(w.id).second) {
      c.Fail(p + "/id", "duplicate wall id " + std::to_string(w.id));
    }
    if (h.RoomIndex(w.room_a) < 0) c.Fail(p + "/rooms/0", "unknown room '" + w.room_a + "'");
    if (h.RoomIndex(w.room_b) < 0) c.Fail(p + "/rooms/1", "unknown room '" + w.room_b + "'");
    if (w.room_a == w.room_b) c.Fail(p + "/rooms", "a wall must join two different rooms");
    auto key = w.room_a < w.room_b ? std::make_pair(w.room_a, w.room_b)
                                   : std::make_pair(w.room_b, w.room_a);
    if (w.room_a != w.room_b && !wall_pairs.insert(key).second) {
      c.Fail(p + "/rooms",
             "rooms '" + w.room_a + "' and '" + w.room_b + "' are already joined by another wall");
    }
    c.Positive(p + "/conductance_w_per_k", w.conductance_w_per_k);
  }

  const SingleZoneConfig& s = h.single_zone;
  c.Positive("/single_zone/floor_capacity_j_per_k", s.floor_capacity_j_per_k);
  c.Positive("/single_zone/air_capacity_j_per_k", s.air_capacity_j_per_k);
  c.NonNegative("/single_zone/solar_gain_w", s.solar_gain_w);
  c.Positive("/single_zone/floor_conductance_w_per_k", s.floor_conductance_w_per_k);
  c.Positive("/single_zone/ambient_conductance_w_per_k", s.ambient_conductance_w_per_k);

  const HeatPumpConfig& hp = h.heat_pump;
  c.Finite("/heat_pump/k0_w", hp.k0_w);
  c.Finite("/heat_pump/c0_w", hp.c0_w);
  c.Finite("/heat_pump/c1", hp.c1);
  c.Finite("/heat_pump/c2_per_w", hp.c2_per_w);
  // The flex MPC's convex form of eq. 4.18 relies on the curve being concave in P_e.
  if (std::isfinite(hp.c2_per_w) && hp.c2_per_w > 0.0) {
    c.Fail("/heat_pump/c2_per_w", "must be <= 0 (the heat curve must be concave in P_e)");
  }
  c.Positive("/heat_pump/electric_power_min_w", hp.electric_power_min_w);
  c.Positive("/heat_pump/electric_power_max_w", hp.electric_power_max_w);
  c.Less("/heat_pump/electric_power_min_w", hp.electric_power_min_w, hp.electric_power_max_w,
         "electric_power_max_w");
  c.InRange("/heat_pump/min_on_time_s", hp.min_on_time_s, 0.0, 86400.0);
  c.InRange("/heat_pump/min_off_time_s", hp.min_off_time_s, 0.0, 86400.0);
  c.InRange("/heat_pump/supply_temperature_min_c", hp.supply_temperature_min_c, 5.0, 80.0);
  c.InRange("/heat_pump/supply_temperature_max_c", hp.supply_temperature_max_c, 5.0, 80.0);
  c.Less("/heat_pump/supply_temperature_min_c", hp.supply_temperature_min_c,
         hp.supply_temperature_max_c, "supply_temperature_max_c");

  const ComfortConfig& cf = h.comfort;
  c.InRange("/comfort/reference_min_c", cf.reference_min_c, 0.0, 40.0);
  c.InRange("/comfort/reference_max_c", cf.reference_max_c, 0.0, 40.0);
  c.Less("/comfort/reference_min_c", cf.reference_min_c, cf.reference_max_c, "reference_max_c");
  c.InRange("/comfort/default_reference_c", cf.default_reference_c, cf.reference_min_c,
            cf.reference_max_c);
  c.InRange("/comfort/floor_temperature_min_c", cf.floor_temperature_min_c, 0.0, 50.0);
  c.InRange("/comfort/floor_temperature_max_c", cf.floor_temperature_max_c, 0.0, 50.0);
  c.Less("/comfort/floor_temperature_min_c", cf.floor_temperature_min_c, cf.floor_temperature_max_c,
         "floor_temperature_max_c");
  c.InRange("/comfort/band_cold_k", cf.band_cold_k, 0.0, 10.0);
  c.InRange("/comfort/band_warm_k", cf.band_warm_k, 0.0, 10.0);

  const OperationConfig& op = h.operation;
  c.InRange("/operation/stale_after_s", op.stale_after_s, 900.0, 7 * 86400.0);
  c.InRange("/operation/frost_reference_c", op.frost_reference_c, 5.0, 20.0);
  c.InRange("/operation/measurement_max_age_s", op.measurement_max_age_s, 60.0, 86400.0);
  c.InRange("/operation/heat_pump_on_threshold_w", op.heat_pump_on_threshold_w, 0.0,
            h.heat_pump.electric_power_min_w);

  c.Positive("/solar/irradiance_full_scale_w_m2", h.solar.irradiance_full_scale_w_m2);
  c.NonNegative("/solar/pv_area_m2", h.solar.pv_area_m2);
  c.InRange("/solar/pv_efficiency", h.solar.pv_efficiency, 0.0, 1.0);

  CheckEstimator(c, "/ekf", h.ekf);
  CheckEstimator(c, "/kf", h.kf);

  const ComfortMpcConfig& cm = h.comfort_mpc;
  c.InRange("/comfort_mpc/sample_time_s", cm.sample_time_s, 60.0, 3600.0);
  c.InRange("/comfort_mpc/horizon_steps", cm.horizon_steps, 1, 96);
  c.InRange("/comfort_mpc/big_m_epsilon_k", cm.big_m_epsilon_k, 0.0, 1.0);
  c.Positive("/comfort_mpc/room_error_scale_k", cm.room_error_scale_k);
  c.Positive("/comfort_mpc/heat_error_scale_w", cm.heat_error_scale_w);
  c.NonNegative("/comfort_mpc/heat_weight_factor", cm.heat_weight_factor);
  c.InRange("/comfort_mpc/max_supply_drop_k", cm.max_supply_drop_k, 0.0, 50.0);
  c.InRange("/flex_mpc/start_cost_dkk", h.flex_mpc.start_cost_dkk, 0.0, 1000.0);
  c.InRange("/flex_mpc/room_check_margin_k", h.flex_mpc.room_check_margin_k, 0.0, 2.0);
  c.Positive("/comfort_mpc/supply_temperature_scale_k", cm.supply_temperature_scale_k);
  c.Positive("/comfort_mpc/slack_weight", cm.slack_weight);
  c.Positive("/comfort_mpc/floor_violation_weight_per_k", cm.floor_violation_weight_per_k);
  c.Positive("/comfort_mpc/floor_violation_weight_per_k2", cm.floor_violation_weight_per_k2);
  c.Positive("/comfort_mpc/time_budget_ms", cm.time_budget_ms);

  const FlexMpcConfig& fm = h.flex_mpc;
  c.InRange("/flex_mpc/sample_time_s", fm.sample_time_s, 60.0, 7200.0);
  c.InRange("/flex_mpc/horizon_steps", fm.horizon_steps, 1, 192);
  c.NonNegative("/flex_mpc/tracking_weight_dkk_per_k2", fm.tracking_weight_dkk_per_k2);
  c.NonNegative("/flex_mpc/terminal_slack_weight_dkk_per_k2", fm.terminal_slack_weight_dkk_per_k2);
  c.Positive("/flex_mpc/time_budget_ms", fm.time_budget_ms);
  c.Positive("/flex_mpc/optimality_gap_dkk", fm.optimality_gap_dkk);
  c.InRange("/flex_mpc/room_below_reference_dkk_per_k_h", fm.room_below_reference_dkk_per_k_h, 0.0,
            1000.0);
  c.InRange("/flex_mpc/room_cold_dkk_per_k_h", fm.room_cold_dkk_per_k_h, 0.0, 1000.0);
  c.InRange("/flex_mpc/room_warm_dkk_per_k_h", fm.room_warm_dkk_per_k_h, 0.0, 1000.0);
  for (FieldProblem& p : ValidateForecastSources(h.forecast_sources, "/forecast_sources")) {
    problems.push_back(std::move(p));
  }
  for (FieldProblem& p : ValidateActuation(h, "/actuation")) problems.push_back(std::move(p));
  for (FieldProblem& p : ValidateGridLimits(h.grid_limits, "/grid_limits")) {
    problems.push_back(std::move(p));
  }
  return problems;
}

FieldProblems ValidateGridLimits(const GridLimitsConfig& g, const std::string& prefix) {
  FieldProblems problems;
  Checker c(&problems);
  c.InRange(prefix + "/max_locks_per_day", g.max_locks_per_day, 0, 24);
  int locks_per_weekday[7] = {0, 0, 0, 0, 0, 0, 0};
  for (size_t i = 0; i < g.windows.size(); ++i) {
    const GridLimitWindowConfig& w = g.windows[i];
    const std::string p = prefix + "/windows/" + std::to_string(i);
    std::set<int> days;
    for (size_t k = 0; k < w.weekdays.size(); ++k) {
      const std::string d = p + "/weekdays/" + std::to_string(k);
      if (w.weekdays[k] < 0 || w.weekdays[k] > 6) {
        c.Fail(d, "must be a weekday, 0 (Monday) .. 6 (Sunday)");
      } else if (!days.insert(w.weekdays[k]).second) {
        c.Fail(d, "lists a weekday twice");
      }
    }
    c.InRange(p + "/start", w.start_minute, 0, 1439);
    c.InRange(p + "/end", w.end_minute, 0, 1439);
    if (w.start_minute == w.end_minute) {
      c.Fail(p + "/end",
             "must differ from start (a window may run past midnight, not a whole day)");
    }
    if (!w.lock) {
      // Section 14a dims, never to zero; a limit of 0 W is a lock and is written as one.
      c.Positive(p + "/electric_power_max_w", w.electric_power_max_w);
      continue;
    }
    bool over = false;
    for (int d = 0; d < 7; ++d) {
      if (!w.weekdays.empty() && !days.count(d)) continue;
      over = ++locks_per_weekday[d] > g.max_locks_per_day || over;
    }
    if (over) {
      c.Fail(p, "one lock window too many on some weekday: at most max_locks_per_day = " +
                    std::to_string(g.max_locks_per_day) + " a day");
    }
  }
  return problems;
}

FieldProblems ValidateForecastSources(const ForecastSourcesConfig& f, const std::string& prefix) {
  FieldProblems problems;
  Checker c(&problems);
  const std::string p = prefix + "/prices", w = prefix + "/weather", t = prefix + "/tariffs";
  if (f.prices.provider != "energi_data_service") {
    c.Fail(p + "/provider", "must be \"energi_data_service\"");
  }
  if (f.prices.area != "DK1" && f.prices.area != "DK2") c.Fail(p + "/area", "must be DK1 or DK2");
  c.InRange(p + "/refresh_interval_s", f.prices.refresh_interval_s, 300.0, 86400.0);
  if (f.weather.provider != "open_meteo") c.Fail(w + "/provider", "must be \"open_meteo\"");
  c.InRange(w + "/latitude_deg", f.weather.latitude_deg, -90.0, 90.0);
  c.InRange(w + "/longitude_deg", f.weather.longitude_deg, -180.0, 180.0);
  c.InRange(w + "/refresh_interval_s", f.weather.refresh_interval_s, 300.0, 86400.0);
  const std::vector<double>& n = f.tariffs.network_tariff_dkk_per_kwh;
  if (!n.empty() && n.size() != 24) {
    c.Fail(t + "/network_tariff_dkk_per_kwh", "must hold 24 values (one per local hour) or none");
  }
  for (size_t i = 0; i < n.size(); ++i) {
    c.InRange(t + "/network_tariff_dkk_per_kwh/" + std::to_string(i), n[i], -5.0, 20.0);
  }
  const std::vector<double>& summer = f.tariffs.network_tariff_summer_dkk_per_kwh;
  if (!summer.empty() && summer.size() != 24) {
    c.Fail(t + "/network_tariff_summer_dkk_per_kwh",
           "must hold 24 values (one per local hour) or none");
  }
  for (size_t i = 0; i < summer.size(); ++i) {
    c.InRange(t + "/network_tariff_summer_dkk_per_kwh/" + std::to_string(i), summer[i], -5.0, 20.0);
  }
  if (!summer.empty() && n.empty()) {
    c.Fail(t + "/network_tariff_dkk_per_kwh",
           "needed with a summer tariff: it is the winter tariff (October to March)");
  }
  c.InRange(t + "/other_dkk_per_kwh", f.tariffs.other_dkk_per_kwh, -5.0, 20.0);
  c.InRange(t + "/vat_factor", f.tariffs.vat_factor, 1.0, 2.0);
  c.InRange(t + "/export_fee_dkk_per_kwh", f.tariffs.export_fee_dkk_per_kwh, -5.0, 20.0);
  c.InRange(t + "/export_price_dkk_per_kwh", f.tariffs.export_price_dkk_per_kwh, -5.0, 20.0);
  return problems;
}

}  // namespace heatmpc
