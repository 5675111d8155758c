#include "service/history.h"

#include <algorithm>
#include <cmath>

#include "core/common/units.h"
#include "core/control/thermostat_estimate.h"
#include "core/signals/tariffs.h"

namespace heatmpc::service {
namespace {

StatusOr<HeldSeries> Held(db::Store* store, const HouseConfig& house, const std::string& name,
                          int64_t from_s, int64_t to_s, bool kelvin) {
  auto points = ReadSeries(store, house, name, from_s, to_s);
  if (!points.ok()) return points.status();
  HeldSeries s;
  for (const db::SeriesPoint& p : *points) {
    s.time_s.push_back(p.time_s);
    s.value.push_back(kelvin ? KelvinFromCelsius(p.value) : p.value);
  }
  return s;
}

}  // namespace

StatusOr<std::vector<db::SeriesPoint>> ReadSeries(db::Store* store, const HouseConfig& house,
                                                  const std::string& name, int64_t from_s,
                                                  int64_t to_s) {
  const std::vector<SeriesInfo> catalogue = SeriesCatalogue(house);
  const SeriesInfo* info = FindSeries(catalogue, name);
  if (info == nullptr) {
    return NotFound("no series '" + name + "' (see history/series)").WithReason("unknown_series");
  }
  if (info->origin != SeriesOrigin::kForecast)
    return store->samples().Series(house.id, name, from_s, to_s);
  const char* kind = name == series::kForecastPrice ? "prices"
                     : name == series::kForecastPv  ? "pv"
                                                    : "weather";
  auto points = store->forecasts().Forecast(house.id, kind, from_s, to_s);
  if (!points.ok()) return points.status();
  std::vector<db::SeriesPoint> out;
  out.reserve(points->size());
  for (const db::ForecastPointRecord& p : *points) {
    double v = p.value_a;
    if (name == series::kForecastOutdoor) v = CelsiusForOutput(p.value_a);
    if (name == series::kForecastIrradiance) v = p.value_b;
    out.push_back({p.time_s, v});
  }
  return out;
}

StatusOr<Kpis> ComputeKpis(db::Store* store, const HouseConfig& house, int64_t from_s, int64_t to_s,
                           double comfort_band_k, double hold_max_s) {
  KpiHistory h;
  h.hold_max_s = hold_max_s;
  h.compressor_on_threshold_w = house.operation.heat_pump_on_threshold_w;
  // Reach back far enough to know the values in force at the window's start; references
  // are written at every step, so a day is plenty.
  const int64_t back_s = from_s - std::max<int64_t>(86400, static_cast<int64_t>(hold_max_s));
  std::vector<double> weights;
  const double area = house.TotalFloorAreaM2();
  for (const RoomConfig& room : house.rooms) {
    auto t = Held(store, house, series::kRoomTemperature + room.id, back_s, to_s, true);
    if (!t.ok()) return t.status();
    auto r = Held(store, house, series::kReference + room.id, back_s, to_s, true);
    if (!r.ok()) return r.status();
    h.room_temperature_k.push_back(std::move(*t));
    h.reference_k.push_back(std::move(*r));
    weights.push_back(area > 0.0 ? room.floor_area_m2 / area : 0.0);
  }
  struct Power {
    const char* name;
    HeldSeries* out;
  };
  for (Power p :
       {Power{series::kElectricPower, &h.electric_power_w}, Power{series::kPvPower, &h.pv_power_w},
        Power{series::kDeliveredHeat, &h.heat_power_w},
        Power{series::kForecastPrice, &h.price_dkk_per_kwh}}) {
    auto s = Held(store, house, p.name, back_s, to_s, false);
    if (!s.ok()) return s.status();
    *p.out = std::move(*s);
  }
  // The export price behind each stored (bill's) price, by the house's export rule.
  const TariffConfig& tariffs = house.forecast_sources.tariffs;
  if (tariffs.export_rule != ExportRule::kNone) {
    h.export_price_dkk_per_kwh.time_s = h.price_dkk_per_kwh.time_s;
    for (size_t i = 0; i < h.price_dkk_per_kwh.value.size(); ++i) {
      h.export_price_dkk_per_kwh.value.push_back(ExportPriceForBillDkkPerKwh(
          h.price_dkk_per_kwh.value[i], h.price_dkk_per_kwh.time_s[i], tariffs));
    }
  }
  // The weather for the thermostat estimate: measured where the house reports it, else the
  // stored forecast; irradiance as the model's solar intensity.
  struct Weather {
    const char* name;
    HeldSeries* out;
    bool kelvin;
    double scale;
  };
  const double full_scale_w_m2 = house.solar.irradiance_full_scale_w_m2;
  for (Weather w : {Weather{series::kOutdoorTemperature, &h.ambient_temperature_k, true, 1.0},
                    Weather{series::kForecastOutdoor, &h.forecast_ambient_temperature_k, true, 1.0},
                    Weather{series::kSolarIrradiance, &h.solar_intensity, false, full_scale_w_m2},
                    Weather{series::kForecastIrradiance, &h.forecast_solar_intensity, false,
                            full_scale_w_m2}}) {
    auto s = Held(store, house, w.name, back_s, to_s, w.kelvin);
    if (!s.ok()) return s.status();
    if (w.scale > 0.0 && w.scale != 1.0) {
      for (double& v : s->value) v /= w.scale;
    }
    *w.out = std::move(*s);
  }
  KpiOptions options{.band_k = comfort_band_k};
  options.thermostat_electric_w = ThermostatElectricPowerFunction(house);
  KpiAccumulator accumulator(weights, options);
  AccumulateHistory(h, from_s, to_s, &accumulator);
  // Counted from the step series, not the events: past the retention window the per-step
  // events are gone and a thinned quarter hour stands for count steps (its value the mean).
  auto steps = store->samples().Series(house.id, series::kSetpointHeatPumpOn, from_s, to_s);
  if (!steps.ok()) return steps.status();
  auto fallbacks = store->samples().Series(house.id, series::kSetpointFallback, from_s, to_s);
  if (!fallbacks.ok()) return fallbacks.status();
  Kpis k = accumulator.Finish();
  k.control_steps = 0;
  for (const db::SeriesPoint& p : *steps) k.control_steps += p.count;
  double fallback_steps = 0.0;
  for (const db::SeriesPoint& p : *fallbacks) fallback_steps += p.value * p.count;
  k.fallback_steps = std::llround(fallback_steps);
  return k;
}

}  // namespace heatmpc::service
