#pragma once
// A house is data, not code: this is the in-memory form of a house file (houses/*.json,
// read by core/io/house_file.h). All parameters keep the units in their names; the
// thesis symbol each one stands for is given next to it.
//
// Thread-safety: a plain value; share it read-only between threads.

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/problems.h"
#include "core/house/actuation.h"
#include "core/house/comfort_mpc_config.h"
#include "core/house/flex_mpc_config.h"

namespace heatmpc {

// One room with underfloor heating (thesis section 3.2.2.1, Tables 3.1, 3.3, 3.5).
struct RoomConfig {
  std::string id;                            // "floor.room", e.g. "0.1"
  std::string name;                          // for people
  int floor = 0;                             // storey, 0 = ground floor
  double floor_area_m2 = 0.0;                // S_ij (eq. 4.10)
  int circuits = 1;                          // heating circuits switched together by one valve
  double nominal_flow_kg_per_s = 0.0;        // q-bar_ij (eq. 3.3)
  double floor_capacity_j_per_k = 0.0;       // C_f,ij
  double air_capacity_j_per_k = 0.0;         // C_r,ij
  double solar_gain_w = 0.0;                 // s_ij, the room's gain at I_s = 1
  double floor_conductance_w_per_k = 0.0;    // U_f,ij, floor <-> room air
  double ambient_conductance_w_per_k = 0.0;  // U_a,ij, room air <-> outdoors
  double floor_bias = 1.0;                   // b_ij (eq. 3.17)
  double return_factor = 1.0;                // a_ij (eq. 3.30)
  // Learnt daily routine of internal gains (cooking, occupants, appliances), W into the
  // room air for each UTC hour of the day, 0..23: a known heat input beside eq. 3.17's
  // (docs/models.md). Empty: none (the thesis model). Fitted by core/identification.
  std::vector<double> daily_gains_w;
};

// Hours in a daily gains profile (RoomConfig::daily_gains_w).
inline constexpr int kDailyGainHours = 24;
// The hour of the day, 0..23 in UTC, whose daily gain applies at time_s.
int DailyGainHour(int64_t time_s);

// An inner wall joining two rooms (thesis section 3.2.2.3, Table 3.4).
struct InnerWallConfig {
  int id = 0;
  std::string room_a;
  std::string room_b;
  double conductance_w_per_k = 0.0;  // U_w,l
};

// The single-zone model of the whole house (thesis section 4.1, Table 4.1).
struct SingleZoneConfig {
  double floor_capacity_j_per_k = 0.0;       // C-bar_f
  double air_capacity_j_per_k = 0.0;         // C-bar_r
  double solar_gain_w = 0.0;                 // s-bar
  double floor_conductance_w_per_k = 0.0;    // U-bar_f
  double ambient_conductance_w_per_k = 0.0;  // U-bar_a
};

// Air-to-water heat pump (thesis section 4.3, Table 4.2, eq. 4.18).
struct HeatPumpConfig {
  double k0_w = 570.3;
  double c0_w = -46.44;
  double c1 = 0.3921;
  double c2_per_w = -4.245e-5;
  double electric_power_min_w = 250.0;  // below this the heat pump is off
  double electric_power_max_w = 1500.0;
  double min_on_time_s = 3600.0;
  double min_off_time_s = 10800.0;  // no restart for 3 h after switching off
  double supply_temperature_min_c = 20.0;
  double supply_temperature_max_c = 35.0;
};

// Comfort and safety bounds (thesis section 1.3.4, Table 8.1; docs/api.md).
struct ComfortConfig {
  double reference_min_c = 15.0;  // the range a client may set a room reference in
  double reference_max_c = 28.0;
  double default_reference_c = 21.0;
  double floor_temperature_min_c = 19.0;
  double floor_temperature_max_c = 29.0;
  // The band around each room's reference that counts as comfortable, K: a room more than
  // band_cold_k below its reference is cold, one more than band_warm_k above it warm (room
  // status, notes, dashboards, the room check, the KPIs). Asymmetric because a homeowner
  // minds a cold room more than one warm after dinner (issue 30). The house file's band_k
  // is shorthand for both sides (docs/house-file.md).
  double band_cold_k = 0.5;
  double band_warm_k = 1.5;
};

// Solar intensity and PV (docs/model-notes.md "Solar intensity and PV").
struct SolarConfig {
  double irradiance_full_scale_w_m2 = 1000.0;  // I_s = G / this
  double pv_area_m2 = 0.0;                     // panels; 0 = none (the thesis house declares 35.8)
  double pv_efficiency = 0.18;
};

// How the house's data arrive and when they count as missing (docs/closed-loop.md, "When things go
// wrong"; docs/house-file.md).
struct OperationConfig {
  // No room measurement for longer than this: setpoints are stale and heating falls back to
  // frost-safe, s. Judged at every step and at every read of the setpoints.
  double stale_after_s = 3600.0;
  // Frost-safe heating: the reference every room is held at while stale, C.
  double frost_reference_c = 16.0;
  // A field's newest value counts for a control step this long after its time (home
  // automation posts one sensor per change), s; older fields are left out and named.
  double measurement_max_age_s = 1800.0;
  // Measured electric power above this means the heat pump runs, W (standby draws some).
  double heat_pump_on_threshold_w = 50.0;
};

// A Kalman filter's tuning (thesis chapters 6 and 7; A.5).
struct EstimatorConfig {
  double sample_time_s = 900.0;
  double initial_temperature_c = 20.0;     // thesis: 293.15 K for every state
  double initial_variance_k2 = 1.0;        // thesis: P_0 = I
  double floor_process_variance_k2 = 1.0;  // Q diagonal for floor states (thesis: I)
  double room_process_variance_k2 = 1.0;   // Q diagonal for room states (thesis: I)
  double measurement_variance_k2 = 1.0;    // R diagonal (thesis: I)
  // Offset-free estimation (Pannocchia & Rawlings 2003): one heat disturbance per zone, W,
  // entering the room air, modelled as a random walk with this variance per sample, W^2.
  // It learns what the model gets wrong about a room (a slab with two layers, occupants,
  // wrong parameters) so that the MPCs plan with it. 0 turns it off (the thesis's filter).
  double heat_disturbance_variance_w2 = 0.0;
  double initial_heat_disturbance_variance_w2 = 1.0e4;  // P_0 for the disturbances, W^2
  bool estimates_heat_disturbance() const { return heat_disturbance_variance_w2 > 0.0; }
};

// Forecasts the server fetches for the house itself (docs/home-automation.md), each off
// unless enabled; what it fetches is stored as an uploaded forecast of the same kind is.
struct PriceSourceConfig {
  bool enabled = false;
  std::string provider = "energi_data_service";  // Energi Data Service's DayAheadPrices
  std::string area = "DK1";                      // bidding zone: "DK1" (west) or "DK2" (east)
  double refresh_interval_s = 3600.0;            // between successful fetches, 300-86400
};

struct WeatherSourceConfig {
  bool enabled = false;
  std::string provider = "open_meteo";  // Open-Meteo's forecast API
  double latitude_deg = 55.79;          // -90..90 (default: DTU Lyngby)
  double longitude_deg = 12.52;         // -180..180
  double refresh_interval_s = 3600.0;   // 300-86400
};

// How PV the heat pump does not use is paid for (docs/prices.md, "The bill's price"):
// nothing (kNone: PV is free and surplus earns nothing, the behaviour before export
// prices), the spot price less a fee (kSpotMinusFee), or a fixed price (kFixed).
enum class ExportRule { kNone, kSpotMinusFee, kFixed };

// What the bill adds to the day-ahead price, so a stored price is the price paid per kWh:
//   import = (spot + network tariff[season][Danish local hour] + other_dkk_per_kwh) * vat_factor
// (core/signals/tariffs.h). A fetched price is spot and gets it; an uploaded price
// (PUT .../forecasts/prices) is taken as the bill's price unless uploaded_prices_are_spot.
// The export price follows export_rule from the spot price, which is recovered from a
// stored price by the inverse of the rule above.
struct TariffConfig {
  // The grid company's tariff by hour of the Danish local day (CET/CEST), 24 values, or
  // empty for none, DKK/kWh (e.g. 0.13 at night, 0.39 in the 17-21 peak). With a summer
  // tariff this is the winter one (Tarifmodel 3.0: October to March).
  std::vector<double> network_tariff_dkk_per_kwh;
  // The summer tariff (April to September, Danish local months), 24 values, or empty: the
  // one above all year.
  std::vector<double> network_tariff_summer_dkk_per_kwh;
  // Every per-kWh charge the same at all hours: electricity tax, the system operator's
  // tariffs, the supplier's markup, DKK/kWh.
  double other_dkk_per_kwh = 0.0;
  double vat_factor = 1.0;  // 1.25 in Denmark; 1-2
  // Uploaded prices are spot prices: the tariffs above are added when they are stored, as
  // for fetched ones. False: an uploaded price is the bill's price as it stands.
  bool uploaded_prices_are_spot = false;
  ExportRule export_rule = ExportRule::kNone;
  double export_fee_dkk_per_kwh = 0.0;    // kSpotMinusFee: export = spot - this
  double export_price_dkk_per_kwh = 0.0;  // kFixed: export = this
  // Whether anything is set: a house without tariff settings plans on the stored price
  // alone and says so in its notes.
  bool Any() const {
    return !network_tariff_dkk_per_kwh.empty() || !network_tariff_summer_dkk_per_kwh.empty() ||
           other_dkk_per_kwh != 0.0 || vat_factor != 1.0 || export_rule != ExportRule::kNone;
  }
};

struct ForecastSourcesConfig {
  PriceSourceConfig prices;
  WeatherSourceConfig weather;
  TariffConfig tariffs;
};

struct HouseConfig {
  std::string id;
  std::string name;
  double water_specific_heat_j_per_kg_k = 4182.0;  // c (section 3.5.2)
  std::vector<RoomConfig> rooms;
  std::vector<InnerWallConfig> inner_walls;
  SingleZoneConfig single_zone;
  HeatPumpConfig heat_pump;
  ComfortConfig comfort;
  SolarConfig solar;
  OperationConfig operation;
  EstimatorConfig ekf;                             // multi-zone EKF, default 900 s
  EstimatorConfig kf = {.sample_time_s = 3600.0};  // single-zone KF
  ComfortMpcConfig comfort_mpc;
  FlexMpcConfig flex_mpc;
  ForecastSourcesConfig forecast_sources;  // optional section "forecast_sources"
  ActuationConfig actuation;               // optional section "actuation"
  GridLimitsConfig grid_limits;            // optional section "grid_limits"

  // Index of a room by id, or -1.
  int RoomIndex(const std::string& room_id) const;
  // Sum over rooms of the daily gains (RoomConfig::daily_gains_w) at time_s, W: the
  // single-zone model's share (chapter 4 lumps the rooms). 0 without profiles.
  double TotalDailyGainW(int64_t time_s) const;
  bool HasDailyGains() const;
  double TotalFloorAreaM2() const;
};

// Checks everything a model needs: positive capacities and conductances, walls joining
// known distinct rooms, unique ids, ranges that make physical sense. Each problem names
// its field by JSON pointer ("/rooms/3/floor_capacity_j_per_k"); empty means valid.
FieldProblems ValidateHouse(const HouseConfig& house);

// The upper layer the house plans with: flex_mpc.upper_layer, with kAuto resolved by the
// heat pump's actuation profile (see UpperLayer). Never kAuto.
UpperLayer ResolvedUpperLayer(const HouseConfig& house);

// The rules of the "forecast_sources" section; paths start with prefix
// ("/forecast_sources" in a house file, "" for the body of PUT .../forecast-sources).
FieldProblems ValidateForecastSources(const ForecastSourcesConfig& config,
                                      const std::string& prefix);

// The rules of the "grid_limits" section (docs/house-file.md): max_locks_per_day 0-24;
// per window weekdays 0-6 without repeats, start and end minutes 0-1439 and different (an
// end at or before the start runs past midnight), a cap's electric_power_max_w finite and
// > 0 W, and on no weekday more lock windows than max_locks_per_day (the window that goes
// over is blamed). Paths start with prefix ("/grid_limits" in a house file).
FieldProblems ValidateGridLimits(const GridLimitsConfig& config, const std::string& prefix);

}  // namespace heatmpc
