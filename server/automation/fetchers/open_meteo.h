#pragma once
// Weather forecasts from Open-Meteo (https://api.open-meteo.com/v1/forecast): hourly
// temperature_2m (°C, at the hour) and shortwave_radiation (W/m², global horizontal
// irradiance, the mean over the hour *before* the time stamp). Response:
// {"latitude", "longitude", "utc_offset_seconds", "hourly_units": {...},
//  "hourly": {"time": [...], "temperature_2m": [...], "shortwave_radiation": [...]}},
// times as Unix seconds (timeformat=unixtime, which we ask for) or local ISO-8601 minutes.
// Stored as WeatherPoints holding until the next point: the radiation of the hour ending
// at t+1h is stored at t, so the hour [t, t+1h) carries its own mean.
//
// Thread-safety: pure functions.

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"

namespace heatmpc::cli {

struct WeatherSample {
  int64_t time_s = 0;
  double outdoor_temperature_c = 0.0;
  double solar_irradiance_w_m2 = 0.0;
};

std::string OpenMeteoPath(double latitude_deg, double longitude_deg);

// kMalformed when the body is not such a response or units differ from °C and W/m².
StatusOr<std::vector<WeatherSample>> ParseOpenMeteo(const std::string& body);

}  // namespace heatmpc::cli
