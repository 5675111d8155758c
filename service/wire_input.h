#pragma once
// The service's wire format in: JSON bodies (docs/api.md) to core types, with the first problem
// found as a Status whose field() is the JSON pointer to blame and reason() a short code
// ("out_of_range", "unknown_room", ...). Used by the REST API, by MQTT payloads and to read
// back stored samples. Nothing here touches storage: a body is fully validated before
// anything is written, so an invalid one changes nothing.
// Units: the wire speaks degrees Celsius; the core types returned are in kelvin.
//
// Status codes: kMalformed (not JSON), kInvalidArgument (well-formed but invalid: types,
// ranges, unknown rooms or fields), kResourceExhausted (more samples or points than the
// limit).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/common/status.h"
#include "core/house/house.h"
#include "core/signals/signals.h"

namespace heatmpc::service {

// Physical ranges accepted on input (docs/api.md: values out of physical range are 422).
struct InputRanges {
  double room_temperature_min_c = -30.0, room_temperature_max_c = 60.0;
  double outdoor_temperature_min_c = -60.0, outdoor_temperature_max_c = 60.0;
  double solar_irradiance_max_w_m2 = 1500.0;
  double water_temperature_min_c = -10.0, water_temperature_max_c = 95.0;
  double electric_power_max_w = 50000.0;
  double pv_power_max_w = 100000.0;
  double price_min_dkk_per_kwh = -20.0, price_max_dkk_per_kwh = 200.0;
};

// kMalformed on malformed JSON (NaN and Infinity are not JSON and land here too), and on
// an empty body (reason empty_body).
StatusOr<nlohmann::json> ParseJsonBody(const std::string& body);

// One sample or {"samples": [...]}; at most max_samples. pointers[i] is the JSON pointer
// of sample i ("" for a single sample, "/samples/3" in a list). A field (or a room's entry)
// that is null, "unavailable" or "unknown" (what Home Assistant sends for a sensor without a
// value) counts as absent: the rest of the sample stands, and *ignored (when given) lists
// the pointers of such fields.
Status ParseMeasurements(const nlohmann::json& body, const HouseConfig& house,
                         const InputRanges& ranges, size_t max_samples,
                         std::vector<Measurement>* samples, std::vector<std::string>* pointers,
                         std::vector<std::string>* ignored = nullptr);
// {"rooms": {"0.1": 21.5}}: (room index, reference in C), inside the house's comfort range.
Status ParseReferences(const nlohmann::json& body, const HouseConfig& house,
                       std::vector<std::pair<int, double>>* references);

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
Status ParseForecast(const nlohmann::json& body, ForecastKind kind, const InputRanges& ranges,
                     size_t max_points, ParsedForecast* forecast);

// {"time": "..."} for POST .../control/step.
StatusOr<int64_t> ParseStepRequest(const nlohmann::json& body);

// The 422 every parser here answers for a bad value: message, reason code and the JSON
// pointer of the field to blame.
Status InvalidField(const std::string& field, const std::string& message,
                    const std::string& reason = "invalid");

// JSON pointer of key under parent (RFC 6901 escaping: "~" -> "~0", "/" -> "~1").
std::string JsonPointer(const std::string& parent, const std::string& key);

}  // namespace heatmpc::service
