#include "server/forecast_bodies.h"

#include <algorithm>
#include <string>

#include "core/common/time.h"
#include "core/common/units.h"

namespace heatmpc::cli {

ForecastBodies ForecastBodiesFor(const Forecasts& f, int64_t now_s) {
  using nlohmann::json;
  json weather = json::array(), prices = json::array(), pv = json::array();
  for (const WeatherPoint& p : f.weather) {
    weather.push_back({{"time", FormatTime(p.time_s)},
                       {"outdoor_temperature_c", CelsiusFromKelvin(p.outdoor_temperature_k)},
                       {"solar_irradiance_w_m2", std::max(0.0, p.solar_irradiance_w_m2)}});
  }
  for (const PricePoint& p : f.prices) {
    prices.push_back({{"time", FormatTime(p.time_s)}, {"price_dkk_per_kwh", p.price_dkk_per_kwh}});
  }
  for (const PvPoint& p : f.pv) {
    pv.push_back({{"time", FormatTime(p.time_s)}, {"pv_power_w", std::max(0.0, p.pv_power_w)}});
  }
  const std::string issued = FormatTime(f.issued_at_s != 0 ? f.issued_at_s : now_s);
  return {json{{"issued_at", issued}, {"points", weather}},
          json{{"issued_at", issued}, {"points", prices}},
          json{{"issued_at", issued}, {"points", pv}}};
}

}  // namespace heatmpc::cli
