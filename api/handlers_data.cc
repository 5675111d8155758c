// Measurements, forecasts and explicit control steps.
#include <nlohmann/json.hpp>

#include "api/handlers.h"
#include "api/json_output.h"
#include "core/common/time.h"
#include "core/common/units.h"

namespace heatmpc::api::handlers {

using nlohmann::json;

Response PostMeasurements(Service* service, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(service, params, &response);
  if (!house) return response;
  json body;
  ApiError error;
  std::vector<Measurement> samples;
  std::vector<std::string> pointers;
  if (!ParseJsonBody(request.body, &body, &error) ||
      !ParseMeasurements(body, house->house(), service->options().ranges,
                         service->options().max_samples_per_request, &samples, &pointers, &error)) {
    return ErrorResponse(error);
  }
  const size_t accepted = samples.size();
  int steps_run = 0;
  if (!house->AddMeasurements(std::move(samples), pointers, &steps_run, &error)) {
    return ErrorResponse(error);
  }
  return JsonResponse(json{{"accepted", accepted}, {"control_steps_run", steps_run}}.dump());
}

Response PutForecast(Service* service, const Request& request, const PathParams& params,
                     ForecastKind kind) {
  Response response;
  auto house = FindHouse(service, params, &response);
  if (!house) return response;
  json body;
  ApiError error;
  ParsedForecast forecast;
  if (!ParseJsonBody(request.body, &body, &error) ||
      !ParseForecast(body, kind, service->options().ranges, service->options().max_forecast_points,
                     &forecast, &error) ||
      !house->PutForecast(kind, forecast, &error)) {
    return ErrorResponse(error);
  }
  return JsonResponse(
      json{{"accepted", forecast.size()}, {"replaced_from", FormatTime(forecast.first_time_s())}}
          .dump());
}

Response GetForecast(Service* service, const Request& request, const PathParams& params,
                     ForecastKind kind) {
  Response response;
  auto house = FindHouse(service, params, &response);
  if (!house) return response;
  auto snapshot = house->snapshot();
  // Default window: from a day before the house's clock onwards.
  const int64_t anchor_s = std::max(snapshot->last_step_s, snapshot->last_measurement_s);
  int64_t from_s = 0, to_s = 0;
  if (!QueryTime(request, "from", anchor_s > 0 ? anchor_s - 86400 : 0, &from_s, &response) ||
      !QueryTime(request, "to", INT64_MAX, &to_s, &response)) {
    return response;
  }
  db::Store* store = service->store();
  const std::string id = house->house().id;
  auto points = store->Forecast(id, ForecastKindName(kind), from_s, to_s);
  auto issued = store->ForecastIssuedAt(id, ForecastKindName(kind));
  if (!points.ok() || !issued.ok()) {
    return ErrorResponse({500, "storage_error", "could not read the forecast", ""});
  }
  json list = json::array();
  for (const db::ForecastPointRecord& p : *points) {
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
      {"issued_at", *issued ? json(FormatTime(*issued)) : json(nullptr)},
      {"points", list}}.dump());
}

Response PostControlStep(Service* service, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(service, params, &response);
  if (!house) return response;
  json body;
  ApiError error;
  int64_t time_s = 0;
  if (!ParseJsonBody(request.body, &body, &error) || !ParseStepRequest(body, &time_s, &error) ||
      !house->RunStep(time_s, &error)) {
    return ErrorResponse(error);
  }
  return JsonResponse(SetpointsJson(*house->snapshot(), house->house()).dump());
}

}  // namespace heatmpc::api::handlers
