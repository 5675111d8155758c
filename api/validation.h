#pragma once
// Request bodies to core types, with the API.md error for the first problem found
// (JSON pointer of the field to blame). Nothing here touches storage: a request is fully
// validated before anything is written, so an invalid request changes nothing.
// Units: the API speaks degrees Celsius; the core types returned are in kelvin.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "api/http_types.h"
#include "core/signals/signals.h"
#include "core/house/house.h"

namespace heatmpc::api {

// Physical ranges accepted on input (API.md: values out of physical range are 422).
struct InputRanges {
  double room_temperature_min_c = -30.0, room_temperature_max_c = 60.0;
  double outdoor_temperature_min_c = -60.0, outdoor_temperature_max_c = 60.0;
  double solar_irradiance_max_w_m2 = 1500.0;
  double water_temperature_min_c = -10.0, water_temperature_max_c = 95.0;
  double electric_power_max_w = 50000.0;
  double pv_power_max_w = 100000.0;
  double price_min_dkk_per_kwh = -20.0, price_max_dkk_per_kwh = 200.0;
};

// 415 unless the content type is application/json (parameters such as charset allowed).
bool CheckJsonContentType(const std::string& content_type, ApiError* error);
// 400 on malformed JSON (NaN and Infinity are not JSON and land here too).
bool ParseJsonBody(const std::string& body, nlohmann::json* out, ApiError* error);

// One sample or {"samples": [...]}; at most max_samples (413 beyond).
bool ParseMeasurements(const nlohmann::json& body, const HouseConfig& house,
                       const InputRanges& ranges, size_t max_samples,
                       std::vector<Measurement>* samples, std::vector<std::string>* pointers,
                       ApiError* error);
// {"rooms": {"0.1": 21.5}}: (room index, reference in C), inside the house's comfort range.
bool ParseReferences(const nlohmann::json& body, const HouseConfig& house,
                     std::vector<std::pair<int, double>>* references, ApiError* error);

enum class ForecastKind { kWeather, kPrices, kPv };
const char* ForecastKindName(ForecastKind kind);  // "weather", "prices", "pv"

struct ParsedForecast {
  int64_t issued_at_s = 0;  // 0 when the body has none
  std::vector<WeatherPoint> weather;
  std::vector<PricePoint> prices;
  std::vector<PvPoint> pv;
  int64_t first_time_s() const;
  size_t size() const;
};
// Points strictly increasing in time, values finite and in range, at most max_points.
bool ParseForecast(const nlohmann::json& body, ForecastKind kind, const InputRanges& ranges,
                   size_t max_points, ParsedForecast* forecast, ApiError* error);

// {"time": "..."} for POST .../control/step.
bool ParseStepRequest(const nlohmann::json& body, int64_t* time_s, ApiError* error);

// The normalised JSON of a sample (UTC time, C), as stored and as parsed back at restart.
nlohmann::json MeasurementToJson(const Measurement& sample, const HouseConfig& house);

}  // namespace heatmpc::api
