#include "service/series_catalogue.h"

#include <algorithm>

#include "core/common/units.h"
#include "core/model/measured_power.h"

namespace heatmpc::service {
namespace {

struct Entry {
  const char* name;  // or the prefix of a per-room series
  const char* unit;
  const char* quantity;
  const char* label;  // per room: after "<room name>: "
  SeriesOrigin origin;
  const char* description;
  bool held;
  bool advanced;
};

constexpr Entry kHouseSeries[] = {
    {series::kOutdoorTemperature, "C", "temperature", "Outdoor temperature",
     SeriesOrigin::kMeasured, "outdoor_temperature_c of the posted samples", false, false},
    {series::kSolarIrradiance, "W/m2", "irradiance", "Solar irradiance", SeriesOrigin::kMeasured,
     "global horizontal irradiance of the posted samples", false, false},
    {series::kSupplyTemperature, "C", "temperature", "Supply water temperature",
     SeriesOrigin::kMeasured, "supply_temperature_c of the posted samples", false, false},
    {series::kReturnTemperature, "C", "temperature", "Return water temperature",
     SeriesOrigin::kMeasured, "return_temperature_c of the posted samples", false, false},
    {series::kElectricPower, "W", "power", "Heat pump electric power", SeriesOrigin::kMeasured,
     "heat_pump_electric_power_w of the posted samples", false, false},
    {series::kPvPower, "W", "power", "PV power", SeriesOrigin::kMeasured,
     "pv_power_w of the posted samples", false, false},
    {series::kDeliveredHeat, "W", "power", "Delivered heat", SeriesOrigin::kDerived,
     "c * (sum of nominal flows of the circuits reported open) * (supply - return) of one "
     "sample (eq. 7.3); only for samples with supply, return and valves",
     false, false},
    {series::kGridPower, "W", "power", "Grid power", SeriesOrigin::kDerived,
     "max(electric - PV, 0) of one sample (eq. 9.28), PV 0 when not reported", false, false},
    {series::kSetpointSupply, "C", "temperature", "Supply temperature setpoint",
     SeriesOrigin::kControlStep, "the supply temperature each control step commanded", true, false},
    {series::kSetpointHeatPumpOn, "on/off", "state", "Heat pump on (setpoint)",
     SeriesOrigin::kControlStep, "1 when the step commanded the heat pump on", true, false},
    {series::kSetpointOpenValves, "count", "count", "Open valves (setpoint)",
     SeriesOrigin::kControlStep, "number of valves the step opened", true, true},
    {series::kSetpointFallback, "on/off", "state", "Fallback setpoint", SeriesOrigin::kControlStep,
     "1 when the step's setpoint came from the fallback rule", true, true},
    {series::kSetpointStale, "on/off", "state", "Stale setpoint", SeriesOrigin::kControlStep,
     "1 when the step had no recent measurement (frost-safe heating)", true, true},
    {series::kSolveTime, "ms", "duration", "Solver time", SeriesOrigin::kControlStep,
     "time the MPC solvers took in the step", true, true},
    {series::kEstimatedMeanRoom, "C", "temperature", "Mean room temperature (estimated)",
     SeriesOrigin::kControlStep, "area-weighted mean of the EKF's room estimates (eq. 4.10)", false,
     true},
    {series::kEstimatedMeanFloor, "C", "temperature", "Mean floor temperature (estimated)",
     SeriesOrigin::kControlStep, "area-weighted mean of the EKF's floor estimates", false, true},
    {series::kPlannedHeat, "W", "power", "Planned heat", SeriesOrigin::kControlStep,
     "the flex plan's heat for the step's hour", true, false},
    {series::kPlannedHeatPumpOn, "on/off", "state", "Heat pump on (plan)",
     SeriesOrigin::kControlStep, "1 when the flex plan had the heat pump on for the step's hour",
     true, false},
    {series::kForecastOutdoor, "C", "temperature", "Outdoor temperature (forecast)",
     SeriesOrigin::kForecast, "the stored weather forecast", false, true},
    {series::kForecastIrradiance, "W/m2", "irradiance", "Solar irradiance (forecast)",
     SeriesOrigin::kForecast, "the stored weather forecast", false, true},
    {series::kForecastPrice, "DKK/kWh", "price", "Electricity price", SeriesOrigin::kForecast,
     "the stored price forecast; each price holds until the next point", true, false},
    {series::kForecastPv, "W", "power", "PV power (forecast)", SeriesOrigin::kForecast,
     "the stored PV forecast", false, true},
};

constexpr Entry kRoomSeries[] = {
    {series::kRoomTemperature, "C", "temperature", "measured temperature", SeriesOrigin::kMeasured,
     "room_temperatures_c of the posted samples", false, false},
    {series::kValveOpen, "on/off", "state", "valve open (reported)", SeriesOrigin::kMeasured,
     "valves_open of the posted samples", true, true},
    {series::kSetpointValveOpen, "on/off", "state", "valve open (setpoint)",
     SeriesOrigin::kControlStep, "1 when the step opened the room's valve", true, false},
    {series::kReference, "C", "temperature", "reference", SeriesOrigin::kControlStep,
     "the reference each control step used", true, false},
    {series::kEstimatedRoom, "C", "temperature", "estimated temperature",
     SeriesOrigin::kControlStep, "the EKF's room air estimate after the step", false, true},
    {series::kEstimatedFloor, "C", "temperature", "estimated floor temperature",
     SeriesOrigin::kControlStep, "the EKF's floor slab estimate after the step", false, true},
};

SeriesInfo Info(const Entry& e, const std::string& name, const std::string& label,
                const std::string& room_id, double slot_s) {
  SeriesInfo info{name,     e.unit,        e.quantity, label,     room_id,
                  e.origin, e.description, e.held,     e.advanced};
  // Prices are published a day ahead and hold until the next point; other forecasts come
  // hourly; samples and step values come every slot.
  const bool price = info.name == series::kForecastPrice;
  if (price) {
    info.hold_s = 2.0 * 86400.0;
  } else if (e.origin == SeriesOrigin::kForecast) {
    info.hold_s = 2.0 * 3600.0;
  } else {
    info.hold_s = 2.0 * slot_s;
  }
  return info;
}

}  // namespace

const char* SeriesOriginName(SeriesOrigin origin) {
  switch (origin) {
    case SeriesOrigin::kMeasured:
      return "measured";
    case SeriesOrigin::kDerived:
      return "derived";
    case SeriesOrigin::kControlStep:
      return "control_step";
    case SeriesOrigin::kForecast:
      return "forecast";
  }
  return "?";
}

std::vector<SeriesInfo> SeriesCatalogue(const HouseConfig& house) {
  std::vector<SeriesInfo> out;
  const double slot_s = house.comfort_mpc.sample_time_s;
  for (const Entry& e : kHouseSeries) out.push_back(Info(e, e.name, e.label, "", slot_s));
  for (const RoomConfig& room : house.rooms) {
    const std::string who = room.name.empty() ? "Room " + room.id : room.name;
    for (const Entry& e : kRoomSeries) {
      out.push_back(Info(e, e.name + room.id, who + ": " + e.label, room.id, slot_s));
    }
  }
  std::sort(out.begin(), out.end(),
            [](const SeriesInfo& a, const SeriesInfo& b) { return a.name < b.name; });
  return out;
}

const SeriesInfo* FindSeries(const std::vector<SeriesInfo>& catalogue, const std::string& name) {
  auto it = std::lower_bound(catalogue.begin(), catalogue.end(), name,
                             [](const SeriesInfo& s, const std::string& n) { return s.name < n; });
  return it != catalogue.end() && it->name == name ? &*it : nullptr;
}

std::vector<std::string> SampleSeriesNames(const HouseConfig& house) {
  std::vector<std::string> names;
  for (const SeriesInfo& s : SeriesCatalogue(house)) {
    if (s.origin == SeriesOrigin::kMeasured || s.origin == SeriesOrigin::kDerived) {
      names.push_back(s.name);
    }
  }
  return names;
}

std::vector<db::SeriesValue> SeriesValuesOfSample(const HouseConfig& house, const Measurement& m) {
  std::vector<db::SeriesValue> v;
  auto add = [&](const char* name, const std::optional<double>& value, bool kelvin) {
    if (value) v.push_back({name, kelvin ? CelsiusForOutput(*value) : *value});
  };
  add(series::kOutdoorTemperature, m.outdoor_temperature_k, true);
  add(series::kSolarIrradiance, m.solar_irradiance_w_m2, false);
  add(series::kSupplyTemperature, m.supply_temperature_k, true);
  add(series::kReturnTemperature, m.return_temperature_k, true);
  add(series::kElectricPower, m.heat_pump_electric_power_w, false);
  add(series::kPvPower, m.pv_power_w, false);
  if (m.supply_temperature_k && m.return_temperature_k && !m.valves_open.empty()) {
    std::vector<bool> open(house.rooms.size(), false);
    for (size_t i = 0; i < open.size() && i < m.valves_open.size(); ++i) {
      open[i] = m.valves_open[i].value_or(false);
    }
    v.push_back({series::kDeliveredHeat, DeliveredHeatPowerW(house, *m.supply_temperature_k,
                                                             *m.return_temperature_k, open)});
  }
  if (m.heat_pump_electric_power_w) {
    v.push_back({series::kGridPower,
                 GridPowerW(*m.heat_pump_electric_power_w, m.pv_power_w.value_or(0.0))});
  }
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    const std::string& id = house.rooms[i].id;
    if (i < m.room_temperature_k.size() && m.room_temperature_k[i]) {
      v.push_back({series::kRoomTemperature + id, CelsiusForOutput(*m.room_temperature_k[i])});
    }
    if (i < m.valves_open.size() && m.valves_open[i]) {
      v.push_back({series::kValveOpen + id, *m.valves_open[i] ? 1.0 : 0.0});
    }
  }
  return v;
}

std::vector<db::SeriesValue> SeriesValuesOfStep(const HouseConfig& house, const StepValues& step) {
  const Setpoints& sp = *step.setpoints;
  std::vector<db::SeriesValue> v;
  v.push_back({series::kSetpointSupply, CelsiusForOutput(sp.supply_temperature_k)});
  v.push_back({series::kSetpointHeatPumpOn, sp.heat_pump_on ? 1.0 : 0.0});
  v.push_back({series::kSetpointFallback, sp.source == SetpointSource::kFallback ? 1.0 : 0.0});
  v.push_back({series::kSetpointStale, sp.stale ? 1.0 : 0.0});
  v.push_back({series::kSolveTime, sp.solve_time_ms});
  int open = 0;
  double area = 0.0, room_sum = 0.0, floor_sum = 0.0;
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    const std::string& id = house.rooms[i].id;
    const bool is_open = i < sp.valves_open.size() && sp.valves_open[i];
    open += is_open ? 1 : 0;
    v.push_back({series::kSetpointValveOpen + id, is_open ? 1.0 : 0.0});
    if (i < step.references_c->size())
      v.push_back({series::kReference + id, (*step.references_c)[i]});
    if (i < step.estimates->size()) {
      const RoomEstimate& e = (*step.estimates)[i];
      v.push_back({series::kEstimatedRoom + id, CelsiusForOutput(e.temperature_k)});
      v.push_back({series::kEstimatedFloor + id, CelsiusForOutput(e.floor_temperature_k)});
      const double a = house.rooms[i].floor_area_m2;
      area += a;
      room_sum += a * e.temperature_k;
      floor_sum += a * e.floor_temperature_k;
    }
  }
  v.push_back({series::kSetpointOpenValves, static_cast<double>(open)});
  if (area > 0.0) {  // eq. 4.10
    v.push_back({series::kEstimatedMeanRoom, CelsiusForOutput(room_sum / area)});
    v.push_back({series::kEstimatedMeanFloor, CelsiusForOutput(floor_sum / area)});
  }
  if (const BudgetPoint* p = step.plan ? step.plan->PointAt(step.slot_s) : nullptr) {
    v.push_back({series::kPlannedHeat, p->heat_power_w});
    v.push_back({series::kPlannedHeatPumpOn, p->heat_pump_on ? 1.0 : 0.0});
  }
  return v;
}

}  // namespace heatmpc::service
