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
  std::vector<std::string> pointers;
  const ServiceOptions& o = c.service->options();
  if (Status s = ParseMeasurements(*body, house->house(), o.ranges, o.max_samples_per_request,
                                   &samples, &pointers);
      !s.ok()) {
    return StatusResponse(s);
  }
  const size_t accepted = samples.size();
  int steps_run = 0;
  if (Status s = house->AddMeasurements(std::move(samples), pointers, &steps_run); !s.ok()) {
    return StatusResponse(s);
  }
  return JsonResponse(json{{"accepted", accepted}, {"control_steps_run", steps_run}}.dump());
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
  return JsonResponse(
      json{{"accepted", forecast.size()}, {"replaced_from", FormatTime(forecast.first_time_s())}}
          .dump());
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
        point["outdoor_temperature_c"] = CelsiusFromKelvin(p.value_a);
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
  return JsonResponse(SetpointsJson(*house->snapshot(), house->house()).dump());
}

}  // namespace heatmpc::api::handlers
