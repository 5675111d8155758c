#pragma once
// The one list of history series a house has: name, unit, what it means to a person, and
// how it is made. Storage names the values it writes from here (SeriesValuesOfSample,
// SeriesValuesOfStep), history reads accept exactly these names, the OpenAPI document
// describes them, and GET .../history/series serves the list with labels so the
// dashboard never re-derives names or units (docs/service.md, "Series").
//
// Thread-safety: free functions over plain values.

#include <string>
#include <vector>

#include "core/house/house.h"
#include "core/signals/signals.h"
#include "db/store.h"

namespace heatmpc::service {

enum class SeriesOrigin {
  kMeasured,     // a field of the posted samples
  kDerived,      // computed from one posted sample (delivered heat, grid power)
  kControlStep,  // written by each control step (setpoints, estimates, the plan's hour)
  kForecast,     // read from the stored forecasts
};
const char* SeriesOriginName(SeriesOrigin origin);  // "measured", "derived", ...

struct SeriesInfo {
  std::string name;      // "room_temperature_c.0.1"
  std::string unit;      // "C", "K", "W", "W/m2", "DKK/kWh", "ms", "on/off", "count"
  std::string quantity;  // what it measures: "temperature", "power", "price", "irradiance",
                         // "state" (0/1), "count", "duration"
  std::string label;     // for people: "Ground floor room 1: measured temperature"
  std::string room_id;   // the room of a per-room series, else ""
  SeriesOrigin origin = SeriesOrigin::kMeasured;
  std::string description;  // how it is made
  bool held = false;        // a value holds until the next one (setpoints, states, prices)
  bool advanced = false;    // diagnostic: a dashboard shows it only when asked
  // How long one point counts for, s: a longer pause between points is a gap (no data),
  // for charts and the KPIs alike. Samples and step values: two slots; forecasts: two of
  // their hourly points; prices: until the next point, at most two days.
  double hold_s = 0.0;
};

// Every series of the house, sorted by name.
std::vector<SeriesInfo> SeriesCatalogue(const HouseConfig& house);
// The entry named `name`, or nullptr.
const SeriesInfo* FindSeries(const std::vector<SeriesInfo>& catalogue, const std::string& name);

// The names, spelled once. Per-room series are prefix + room id.
namespace series {
inline constexpr const char* kOutdoorTemperature = "outdoor_temperature_c";
inline constexpr const char* kSolarIrradiance = "solar_irradiance_w_m2";
inline constexpr const char* kSupplyTemperature = "supply_temperature_c";
inline constexpr const char* kReturnTemperature = "return_temperature_c";
inline constexpr const char* kElectricPower = "heat_pump_electric_power_w";
inline constexpr const char* kPvPower = "pv_power_w";
inline constexpr const char* kDeliveredHeat = "delivered_heat_power_w";
inline constexpr const char* kGridPower = "grid_power_w";
inline constexpr const char* kRoomTemperature = "room_temperature_c.";
inline constexpr const char* kValveOpen = "valve_open.";
inline constexpr const char* kSetpointSupply = "setpoint_supply_temperature_c";
inline constexpr const char* kSetpointHeatPumpOn = "setpoint_heat_pump_on";
inline constexpr const char* kSetpointOpenValves = "setpoint_open_valves";
inline constexpr const char* kSetpointFallback = "setpoint_fallback";
inline constexpr const char* kSetpointStale = "setpoint_stale";
inline constexpr const char* kSetpointValveOpen = "setpoint_valve_open.";
inline constexpr const char* kSolveTime = "solve_time_ms";
inline constexpr const char* kReference = "reference_c.";
inline constexpr const char* kEstimatedRoom = "estimated_room_temperature_c.";
inline constexpr const char* kEstimatedFloor = "estimated_floor_temperature_c.";
inline constexpr const char* kEstimatedMeanRoom = "estimated_mean_room_temperature_c";
inline constexpr const char* kEstimatedMeanFloor = "estimated_mean_floor_temperature_c";
inline constexpr const char* kPlannedHeat = "planned_heat_power_w";
inline constexpr const char* kPlannedHeatPumpOn = "planned_heat_pump_on";
inline constexpr const char* kForecastPrefix = "forecast.";
inline constexpr const char* kForecastOutdoor = "forecast.outdoor_temperature_c";
inline constexpr const char* kForecastIrradiance = "forecast.solar_irradiance_w_m2";
inline constexpr const char* kForecastPrice = "forecast.price_dkk_per_kwh";
inline constexpr const char* kForecastPv = "forecast.pv_power_w";
}  // namespace series

// The series a posted sample writes (measured and derived), in C and W.
std::vector<db::SeriesValue> SeriesValuesOfSample(const HouseConfig& house, const Measurement& m);
// Every name SeriesValuesOfSample can write: a sample posted again at the same time
// replaces all of them.
std::vector<std::string> SampleSeriesNames(const HouseConfig& house);

// What one control step records at its slot.
struct StepValues {
  const Setpoints* setpoints = nullptr;
  const std::vector<double>* references_c = nullptr;  // house order
  const std::vector<RoomEstimate>* estimates = nullptr;
  const BudgetPlan* plan = nullptr;  // the plan in force after the step, or nullptr
  int64_t slot_s = 0;
};
std::vector<db::SeriesValue> SeriesValuesOfStep(const HouseConfig& house, const StepValues& step);

}  // namespace heatmpc::service
