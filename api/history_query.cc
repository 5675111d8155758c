#include "api/history_query.h"

#include <algorithm>
#include <cmath>

#include "core/common/units.h"

namespace heatmpc::api {
namespace {

// Value of a step function (points sorted) at time t: the newest point at or before t.
class StepLookup {
 public:
  explicit StepLookup(const std::vector<db::SeriesPoint>& points) : points_(points) {}
  bool At(int64_t t, double* value) {
    while (next_ < points_.size() && points_[next_].time_s <= t) ++next_;
    if (next_ == 0) return false;
    *value = points_[next_ - 1].value;
    return true;
  }

 private:
  const std::vector<db::SeriesPoint>& points_;
  size_t next_ = 0;
};

// Duration each sample holds: to the next sample or the window end, capped.
double HoldS(const std::vector<db::SeriesPoint>& points, size_t i, int64_t to_s,
             double hold_max_s) {
  const int64_t end_s = i + 1 < points.size() ? points[i + 1].time_s : to_s;
  return std::clamp(static_cast<double>(end_s - points[i].time_s), 0.0, hold_max_s);
}

}  // namespace

StatusOr<std::vector<db::SeriesPoint>> ReadSeries(db::Store* store, const HouseConfig& house,
                                                  const std::string& series, int64_t from_s,
                                                  int64_t to_s) {
  const std::string prefix = "forecast.";
  if (series.compare(0, prefix.size(), prefix) != 0) {
    return store->Series(house.id, series, from_s, to_s);
  }
  const std::string name = series.substr(prefix.size());
  const char* kind = name == "price_dkk_per_kwh" ? "prices"
                     : name == "pv_power_w"      ? "pv"
                                                 : "weather";
  auto points = store->Forecast(house.id, kind, from_s, to_s);
  if (!points.ok()) return points.status();
  std::vector<db::SeriesPoint> out;
  out.reserve(points->size());
  for (const db::ForecastPointRecord& p : *points) {
    double v = p.value_a;
    if (name == "outdoor_temperature_c") v = CelsiusFromKelvin(p.value_a);
    if (name == "solar_irradiance_w_m2") v = p.value_b;
    out.push_back({p.time_s, v});
  }
  return out;
}

StatusOr<Kpis> ComputeKpis(db::Store* store, const HouseConfig& house, int64_t from_s, int64_t to_s,
                           double comfort_band_k, double hold_max_s) {
  Kpis k;
  double squared_sum = 0.0;
  for (const RoomConfig& room : house.rooms) {
    auto temps = store->Series(house.id, "room_temperature_c." + room.id, from_s, to_s);
    if (!temps.ok()) return temps.status();
    // References are written at every step and at every change; look back a day for the
    // one in force at the window's start.
    auto refs = store->Series(house.id, "reference_c." + room.id, from_s - 86400, to_s);
    if (!refs.ok()) return refs.status();
    StepLookup ref(*refs);
    for (size_t i = 0; i < temps->size(); ++i) {
      const db::SeriesPoint& p = (*temps)[i];
      double reference_c = house.comfort.default_reference_c;
      ref.At(p.time_s, &reference_c);
      const double deviation_k = p.value - reference_c;
      squared_sum += deviation_k * deviation_k;
      ++k.room_samples;
      const double outside_k = std::max(0.0, std::abs(deviation_k) - comfort_band_k);
      k.discomfort_kh += outside_k * HoldS(*temps, i, to_s, hold_max_s) / kSecondsPerHour;
    }
  }
  if (k.room_samples > 0) k.comfort_rms_k = std::sqrt(squared_sum / k.room_samples);
  auto power = store->Series(house.id, "heat_pump_electric_power_w", from_s, to_s);
  auto pv = store->Series(house.id, "pv_power_w", from_s - 3600, to_s);
  auto prices = ReadSeries(store, house, "forecast.price_dkk_per_kwh", from_s - 86400, to_s);
  if (!power.ok()) return power.status();
  if (!pv.ok()) return pv.status();
  if (!prices.ok()) return prices.status();
  StepLookup pv_at(*pv), price_at(*prices);
  for (size_t i = 0; i < power->size(); ++i) {
    const db::SeriesPoint& p = (*power)[i];
    const double hold_s = HoldS(*power, i, to_s, hold_max_s);
    double pv_w = 0.0, price = 0.0;
    pv_at.At(p.time_s, &pv_w);
    price_at.At(p.time_s, &price);
    const double grid_w = std::max(0.0, p.value - pv_w);
    k.energy_kwh += KilowattHoursFromWattSeconds(p.value * hold_s);
    const double grid_kwh = KilowattHoursFromWattSeconds(grid_w * hold_s);
    k.grid_energy_kwh += grid_kwh;
    k.cost_dkk += grid_kwh * price;
  }
  auto fallbacks = store->CountEvents(house.id, "fallback", from_s, to_s);
  if (!fallbacks.ok()) return fallbacks.status();
  k.fallback_steps = *fallbacks;
  return k;
}

}  // namespace heatmpc::api
