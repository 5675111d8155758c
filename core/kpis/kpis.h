#pragma once
// Key performance indicators of a heated house over a window: the one implementation used
// by `heatmpc simulate` (fed the plant's exact steps) and by GET .../kpis (fed the stored
// history, each sample held until the next one). Definitions (docs/kpis.md):
//
// * Discomfort, BOPTEST style: per room the time integral of the distance of the room
//   temperature outside the band [reference - band_cold_k, reference + band_warm_k], K h,
//   split into too cold and too warm; the total, the mean over rooms and the worst room.
// * mean_error_k_per_room: the time mean of (room temperature - reference), K.
// * comfort_rms_k: RMS over rooms and time of (room temperature - reference), K.
// * comfort_rms_mean_k: the thesis's measure (eq. 10.1): RMS over time of the area-weighted
//   mean room temperature minus the area-weighted mean reference, K (only while every room
//   is known).
// * Energies, kWh: heat into the floors, heat-pump electricity, grid import
//   (max(P_e - P_pv, 0)), PV; cost_dkk: the integral of price times grid import.
// * thermostat_estimate_*: what the commissioned thermostat would have drawn and cost over
//   the same hours (KpiOptions::thermostat_electric_w, a steady-state estimate from the
//   house file: core/control/thermostat_estimate.h), where the ambient temperature, every
//   reference and the electric power are known; grid import and money as above.
// * export_energy_kwh, export_income_dkk: PV sent to the grid, max(P_pv - P_e, 0), and
//   what it earned at the export price in force (the house's export rule), where the
//   electric power, the PV and an export price are known.
// * Counts: control steps, fallback steps, compressor starts, low-load stops (the compressor
//   stopping on its own at low load), and, from simulations, commanded starts and restarts
//   the plant refused inside its minimum off-time.
// An unknown value (NaN: no sample within the hold limit) leaves the KPIs that need it
// out of that interval; `known_hours` says how much of each was covered.
//
// Thread-safety: a KpiAccumulator is used by one thread at a time.

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace heatmpc {

struct KpiOptions {
  // The comfort band around each room's reference, K: cold discomfort counts below
  // reference - band_cold_k, warm above reference + band_warm_k. A side < 0 (the default)
  // takes band_k, the symmetric shorthand.
  double band_k = 1.0;
  double band_cold_k = -1.0;
  double band_warm_k = -1.0;
  double ColdK() const { return band_cold_k >= 0.0 ? band_cold_k : band_k; }
  double WarmK() const { return band_warm_k >= 0.0 ? band_warm_k : band_k; }
  // The thermostat estimate's mean electric power over an interval, W, from its start time
  // (s), the area-weighted mean reference (K), the ambient temperature (K) and the solar
  // intensity (G / full scale). Empty: no estimate.
  std::function<double(int64_t, double, double, double)> thermostat_electric_w = nullptr;
};

struct Kpis {
  double band_k = 1.0;  // the symmetric shorthand as given (KpiOptions::band_k)
  double band_cold_k = 1.0;
  double band_warm_k = 1.0;
  // Per room, the mean over time of (room temperature - reference), K: a room that sits
  // 0.2 K below its reference inside its band shows here, not in the discomfort.
  std::vector<double> mean_error_k_per_room;
  std::vector<double> discomfort_kh_per_room;
  std::vector<double> discomfort_cold_kh_per_room;
  std::vector<double> discomfort_warm_kh_per_room;
  double discomfort_kh = 0.0;  // total over rooms
  double discomfort_cold_kh = 0.0;
  double discomfort_warm_kh = 0.0;
  double discomfort_kh_mean_room = 0.0;
  double discomfort_kh_worst_room = 0.0;
  int worst_room = -1;  // index of the worst room; -1 when there are no rooms
  double comfort_rms_k = 0.0;
  double comfort_rms_mean_k = 0.0;
  double heat_kwh = 0.0;
  double energy_kwh = 0.0;  // heat-pump electricity
  double grid_energy_kwh = 0.0;
  double pv_kwh = 0.0;
  double cost_dkk = 0.0;
  double export_energy_kwh = 0.0;
  double export_income_dkk = 0.0;
  double export_known_hours = 0.0;  // hours with power, PV and an export price known
  // The thermostat estimate over the hours it was known (thermostat_estimate_known_hours,
  // always inside energy_known_hours): electricity, grid import and money at the same
  // prices. Savings = thermostat_estimate_cost_dkk - cost_dkk over those hours.
  double thermostat_estimate_energy_kwh = 0.0;
  double thermostat_estimate_grid_energy_kwh = 0.0;
  double thermostat_estimate_cost_dkk = 0.0;
  double thermostat_estimate_known_hours = 0.0;
  // The measured cost over the same hours as the estimate (the comparison's other side).
  double cost_while_estimated_dkk = 0.0;
  int64_t control_steps = 0;
  int64_t fallback_steps = 0;
  int64_t compressor_starts = 0;
  int64_t low_load_stops = 0;
  int64_t commanded_starts = 0;  // simulations: off -> on commands
  int64_t refused_restarts = 0;  // simulations: on-commands refused inside the lockout
  // Simulations with grid limits: minutes inside lock windows in which the heat pump was
  // commanded on with open circuits (the plant keeps the compressor off; 0 for a controller
  // that obeys locks), and minutes the plant held the compressor at a cap below what it
  // was asked.
  double compressor_minutes_in_locks = 0.0;
  double dimmed_minutes = 0.0;
  double hours = 0.0;               // length of the window that was accumulated
  double room_known_hours = 0.0;    // room-hours with both temperature and reference known
  double energy_known_hours = 0.0;  // hours with the electric power known
  double heat_known_hours = 0.0;    // hours with the delivered heat known
  double pv_known_hours = 0.0;      // hours with the PV power known
  // Whether low-load stops were counted (the plant knows them; measured data does not).
  bool low_load_stops_counted = false;
  // Controller time per control step, ms (nearest rank; simulations only).
  double step_ms_median = 0.0;
  double step_ms_p99 = 0.0;
  double step_ms_max = 0.0;
};

// One stretch of time over which every value is constant. NaN marks a value not known.
struct KpiInterval {
  double duration_s = 0.0;
  const std::vector<double>* room_temperature_k = nullptr;  // one per room
  const std::vector<double>* reference_k = nullptr;         // one per room
  double electric_power_w = 0.0;
  double pv_power_w = 0.0;  // NaN: taken as 0 (no PV reported)
  double heat_power_w = 0.0;
  double price_dkk_per_kwh = 0.0;  // NaN: no cost for the interval
  // What PV sent to the grid earns, DKK/kWh (NaN: no export price, no export figures).
  double export_price_dkk_per_kwh = std::numeric_limits<double>::quiet_NaN();
  // For the thermostat estimate (NaN: unknown, no estimate; solar unknown counts as 0).
  int64_t start_time_s = 0;
  double ambient_temperature_k = std::numeric_limits<double>::quiet_NaN();
  double solar_intensity = std::numeric_limits<double>::quiet_NaN();
};

class KpiAccumulator {
 public:
  // area_weights: one per room, summing to 1 (eq. 4.10).
  KpiAccumulator(std::vector<double> area_weights, const KpiOptions& options);

  void AddInterval(const KpiInterval& interval);
  void AddControlStep(bool fallback, double step_ms, bool commanded_start);
  void AddCompressorStart() { ++kpis_.compressor_starts; }
  void AddLowLoadStop() { ++kpis_.low_load_stops; }
  void CountLowLoadStops() { kpis_.low_load_stops_counted = true; }
  void AddRefusedRestart() { ++kpis_.refused_restarts; }
  void AddCompressorSecondsInLocks(double s) { kpis_.compressor_minutes_in_locks += s / 60.0; }
  void AddDimmedSeconds(double s) { kpis_.dimmed_minutes += s / 60.0; }
  Kpis Finish() const;

 private:
  std::vector<double> weights_;
  KpiOptions options_;
  Kpis kpis_;
  std::vector<double> cold_ks_, warm_ks_;         // per room, K s
  std::vector<double> error_ks_, error_known_s_;  // per room, K s and s
  double room_squared_k2s_ = 0.0, room_known_s_ = 0.0;
  double mean_squared_k2s_ = 0.0, mean_known_s_ = 0.0;
  double time_s_ = 0.0, energy_known_s_ = 0.0, heat_known_s_ = 0.0, pv_known_s_ = 0.0;
  double estimate_known_s_ = 0.0, export_known_s_ = 0.0;
  std::vector<double> step_ms_;
};

// A step function: value[i] holds from time_s[i] until time_s[i + 1], but at most hold_max_s
// (longer gaps count as unknown). Times strictly increasing.
struct HeldSeries {
  std::vector<int64_t> time_s;
  std::vector<double> value;
};

// Stored history of a house as KPI input (the service's feeder).
struct KpiHistory {
  std::vector<HeldSeries> room_temperature_k;  // one per room
  std::vector<HeldSeries> reference_k;         // one per room
  HeldSeries electric_power_w, pv_power_w, heat_power_w, price_dkk_per_kwh;
  // The export price at each price point (empty: the house has no export rule), held as
  // the price is.
  HeldSeries export_price_dkk_per_kwh;
  // For the thermostat estimate: the measured outdoor temperature (K) and solar intensity
  // where known, else the weather forecast's (held weather_forecast_hold_max_s).
  HeldSeries ambient_temperature_k, forecast_ambient_temperature_k;
  HeldSeries solar_intensity, forecast_solar_intensity;
  double hold_max_s = 1800.0;  // measured and derived samples
  double weather_forecast_hold_max_s = 3 * 3600.0;
  // A reference and a price are in force until the next one (a day or two of data
  // without a new point still counts).
  double reference_hold_max_s = 2 * 86400.0;
  double price_hold_max_s = 2 * 86400.0;
  // Electric power above this means the compressor runs: a rise across it between two
  // consecutive samples counts as a compressor start, W.
  double compressor_on_threshold_w = 0.0;
};

// Feeds [from_s, to_s) of the history to the accumulator as intervals between the union of
// all change points, with each series held (and NaN past its hold limit).
void AccumulateHistory(const KpiHistory& history, int64_t from_s, int64_t to_s,
                       KpiAccumulator* accumulator);

// Nearest-rank percentile (p in (0, 1]) of a sample; 0 for an empty one.
double NearestRankPercentile(std::vector<double> values, double p);

}  // namespace heatmpc
