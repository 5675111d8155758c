#include "server/automation/fetchers/open_meteo.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/common/time.h"

namespace heatmpc::cli {
namespace {

using nlohmann::json;

// The string at key of object, fallback when absent; nullopt when it is there but no string.
std::optional<std::string> StringOr(const json& object, const char* key, const char* fallback) {
  auto it = object.find(key);
  if (it == object.end()) return std::string(fallback);
  if (!it->is_string()) return std::nullopt;
  return it->get<std::string>();
}

// Whether value is an integer in [low, high] (high >= 0), unsigned ones included.
bool IntegerIn(const json& value, int64_t low, int64_t high) {
  if (value.is_number_unsigned()) return value.get<uint64_t>() <= static_cast<uint64_t>(high);
  return value.is_number_integer() && value.get<int64_t>() >= low && value.get<int64_t>() <= high;
}

// Times inside the years 0000-9999 (what ParseTime reads), so that shifting one by an
// hour or by the UTC offset cannot overflow.
constexpr int64_t kFirstS = -62167219200, kLastS = 253402300799;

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
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e400
    return Malformed(std::string("Open-Meteo answered no JSON: ") + e.what());
  }
  if (!d.is_object()) return Malformed("Open-Meteo answered no object");
  if (d.contains("error") && d["error"] == true) {
    return Malformed("Open-Meteo refused the request: " +
                     StringOr(d, "reason", "?").value_or("(no reason given)"));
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
    if (!u.is_object()) return Malformed("\"hourly_units\" is not an object");
    if (StringOr(u, "temperature_2m", "°C") != "°C") {
      return Malformed("temperature_2m is not in °C");
    }
    if (StringOr(u, "shortwave_radiation", "W/m²") != "W/m²") {
      return Malformed("shortwave_radiation is not in W/m²");
    }
  }
  int64_t offset_s = 0;
  if (auto it = d.find("utc_offset_seconds"); it != d.end()) {
    // Zones run from UTC-12 to UTC+14; a day either way is already no zone.
    if (!IntegerIn(*it, -86400, 86400)) {
      return Malformed("utc_offset_seconds " + it->dump() + " is not an offset in seconds");
    }
    offset_s = it->get<int64_t>();
  }
  std::map<int64_t, double> temperature_at, radiation_at;
  for (size_t i = 0; i < times.size(); ++i) {
    int64_t t = 0;
    if (times[i].is_number_integer()) {
      if (!IntegerIn(times[i], kFirstS, kLastS)) {
        return Malformed("time " + times[i].dump() + " is outside the years 0000-9999");
      }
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
