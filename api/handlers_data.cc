// Measurements, forecasts and explicit control steps.
#include <nlohmann/json.hpp>

#include "api/handlers.h"
#include "core/common/time.h"
#include "core/common/units.h"
#include "service/wire_output.h"

namespace heatmpc::api::handlers {

using nlohmann::json;
using namespace heatmpc::service;

Response PostMeasurements(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  std::vector<Measurement> samples;
  std::vector<std::string> pointers, ignored;
  const ServiceOptions& o = c.service->options();
  if (Status s = ParseMeasurements(*body, house->house(), o.ranges, o.max_samples_per_request,
                                   &samples, &pointers, &ignored);
      !s.ok()) {
    return StatusResponse(s);
  }
  const size_t accepted = samples.size();
  MeasurementsOutcome outcome;
  if (Status s = house->AddMeasurements(std::move(samples), pointers, &outcome); !s.ok()) {
    return StatusResponse(s);
  }
  json answer = {{"accepted", accepted}, {"control_steps_run", outcome.steps_run}};
  // Fields sent without a value (null, "unavailable", "unknown") were left out; the rest
  // of their sample stands.
  if (!ignored.empty()) answer["ignored"] = ignored;
  if (!outcome.warnings.empty()) answer["warnings"] = outcome.warnings;
  return JsonResponse(answer.dump());
}

Response DeleteMeasurements(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  // Both ends required: deleting a house's whole history is DELETE /api/v1/houses/{id}.
  if (!request.query.count("from") || !request.query.count("to")) {
    return ErrorResponse({422, "missing", "from and to are required (ISO-8601)",
                          request.query.count("from") ? "to" : "from"});
  }
  int64_t from_s = 0, to_s = 0;
  if (!QueryTime(request, "from", 0, &from_s, &response) ||
      !QueryTime(request, "to", 0, &to_s, &response)) {
    return response;
  }
  if (to_s <= from_s) return ErrorResponse({422, "invalid", "'to' must be after 'from'", "to"});
  int64_t deleted = 0;
  if (Status s = house->DeleteMeasurements(from_s, to_s, &deleted); !s.ok()) {
    return StatusResponse(s);
  }
  return JsonResponse(
      json{{"deleted", deleted}, {"from", FormatTime(from_s)}, {"to", FormatTime(to_s)}}.dump());
}

Response PostClockRewind(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  // {"to": "..."}: the same shape as a step request, under its own key.
  if (!body->is_object() || body->size() != 1 || !body->contains("to")) {
    return ErrorResponse({422, "invalid", "the body must be {\"to\": \"<ISO-8601 time>\"}",
                          body->is_object() && !body->contains("to") ? "/to" : ""});
  }
  StatusOr<int64_t> to_s = ParseStepRequest(json{{"time", (*body)["to"]}});
  if (!to_s.ok()) return StatusResponse(Status(to_s.status()).WithField("/to"));
  if (Status s = house->Rewind(*to_s); !s.ok()) return StatusResponse(s);
  return JsonResponse(
      SetpointsJson(*house->snapshot(), house->house(), c.service->options().now_s()).dump());
}

Response PutForecast(const Context& c, const Request& request, const PathParams& params,
                     ForecastKind kind) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  ParsedForecast forecast;
  const ServiceOptions& o = c.service->options();
  if (Status s = ParseForecast(*body, kind, o.ranges, o.max_forecast_points, &forecast); !s.ok()) {
    return StatusResponse(s);
  }
  if (Status s = house->PutForecast(kind, forecast); !s.ok()) return StatusResponse(s);
  json answer = {{"accepted", forecast.size()},
                 {"replaced_from", FormatTime(forecast.first_time_s())}};
  // Where the stored price came from: the bill's price as uploaded, or spot plus tariffs.
  if (kind == ForecastKind::kPrices) {
    answer["stored_as"] =
        house->tariffs().uploaded_prices_are_spot ? "spot_plus_tariffs" : "as_given";
  }
  return JsonResponse(answer.dump());
}

Response GetForecast(const Context& c, const Request& request, const PathParams& params,
                     ForecastKind kind) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  auto snapshot = house->snapshot();
  // Default window: from a day before the house's clock onwards.
  const int64_t anchor_s = std::max(snapshot->last_step_s, snapshot->last_measurement_s);
  int64_t from_s = 0, to_s = 0;
  if (!QueryTime(request, "from", anchor_s > 0 ? anchor_s - 86400 : 0, &from_s, &response) ||
      !QueryTime(request, "to", INT64_MAX, &to_s, &response)) {
    return response;
  }
  StatusOr<ForecastReading> reading = house->ReadForecast(kind, from_s, to_s);
  if (!reading.ok()) return StatusResponse(reading.status());
  json list = json::array();
  for (const db::ForecastPointRecord& p : reading->points) {
    json point = {{"time", FormatTime(p.time_s)}};
    switch (kind) {
      case ForecastKind::kWeather:
        point["outdoor_temperature_c"] = CelsiusForOutput(p.value_a);
        point["solar_irradiance_w_m2"] = p.value_b;
        break;
      case ForecastKind::kPrices:
        point["price_dkk_per_kwh"] = p.value_a;
        break;
      case ForecastKind::kPv:
        point["pv_power_w"] = p.value_a;
        break;
    }
    list.push_back(point);
  }
  return JsonResponse(json{
      {"issued_at", reading->issued_at_s ? json(FormatTime(reading->issued_at_s)) : json(nullptr)},
      {"points", list}}.dump());
}

Response PostControlStep(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  StatusOr<int64_t> time_s = ParseStepRequest(*body);
  if (!time_s.ok()) return StatusResponse(time_s.status());
  if (Status s = house->RunStep(*time_s); !s.ok()) return StatusResponse(s);
  return JsonResponse(
      SetpointsJson(*house->snapshot(), house->house(), c.service->options().now_s()).dump());
}

}  // namespace heatmpc::api::handlers
