#include "server/fetchers/open_meteo.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "core/common/time.h"

namespace heatmpc::cli {
namespace {

using nlohmann::json;

}  // namespace

std::string OpenMeteoPath(double latitude_deg, double longitude_deg) {
  char coordinates[96];
  std::snprintf(coordinates, sizeof coordinates, "latitude=%.4f&longitude=%.4f", latitude_deg,
                longitude_deg);
  return std::string("/v1/forecast?") + coordinates +
         "&hourly=temperature_2m,shortwave_radiation&timezone=GMT&timeformat=unixtime"
         "&past_days=1&forecast_days=3";
}

StatusOr<std::vector<WeatherSample>> ParseOpenMeteo(const std::string& body) {
  json d;
  try {
    d = json::parse(body);
  } catch (const json::parse_error& e) {
    return Malformed(std::string("Open-Meteo answered no JSON: ") + e.what());
  }
  if (!d.is_object()) return Malformed("Open-Meteo answered no object");
  if (d.contains("error") && d["error"] == true) {
    return Malformed("Open-Meteo refused the request: " + d.value("reason", std::string("?")));
  }
  if (!d.contains("hourly") || !d["hourly"].is_object()) return Malformed("no \"hourly\" object");
  const json& h = d["hourly"];
  for (const char* key : {"time", "temperature_2m", "shortwave_radiation"}) {
    if (!h.contains(key) || !h[key].is_array()) {
      return Malformed(std::string("no hourly \"") + key + "\" array");
    }
  }
  const json& times = h["time"];
  const json& temperature = h["temperature_2m"];
  const json& radiation = h["shortwave_radiation"];
  if (temperature.size() != times.size() || radiation.size() != times.size()) {
    return Malformed("hourly arrays of different lengths");
  }
  if (d.contains("hourly_units")) {
    const json& u = d["hourly_units"];
    if (u.value("temperature_2m", std::string("°C")) != "°C") {
      return Malformed("temperature_2m is not in °C");
    }
    if (u.value("shortwave_radiation", std::string("W/m²")) != "W/m²") {
      return Malformed("shortwave_radiation is not in W/m²");
    }
  }
  const int64_t offset_s = d.value("utc_offset_seconds", 0);
  std::map<int64_t, double> temperature_at, radiation_at;
  for (size_t i = 0; i < times.size(); ++i) {
    int64_t t = 0;
    if (times[i].is_number_integer()) {
      t = times[i].get<int64_t>();
    } else if (times[i].is_string()) {
      auto parsed = ParseTime(times[i].get<std::string>() + ":00Z");
      if (!parsed) return Malformed("time " + times[i].dump() + " is not ISO-8601");
      t = *parsed - offset_s;
    } else {
      return Malformed("time " + times[i].dump() + " is neither Unix seconds nor ISO-8601");
    }
    if (temperature[i].is_number()) temperature_at[t] = temperature[i].get<double>();
    // The mean of the hour ending at t: it belongs to the hour starting at t - 1 h.
    if (radiation[i].is_number()) radiation_at[t - 3600] = radiation[i].get<double>();
  }
  std::vector<WeatherSample> out;
  for (const auto& [t, c] : temperature_at) {
    auto r = radiation_at.find(t);
    if (r == radiation_at.end() || !std::isfinite(c) || !std::isfinite(r->second)) continue;
    out.push_back({t, c, std::max(0.0, r->second)});
  }
  if (out.empty()) return NotFound("Open-Meteo's response holds no complete hour");
  return out;
}

}  // namespace heatmpc::cli
