#include "api/routes.h"

#include "api/handlers.h"
#include "api/handlers_automation.h"

namespace heatmpc::api {

std::unique_ptr<Router> BuildRouter(service::Service* service, const ApiOptions& options) {
  using namespace handlers;
  using service::ForecastKind;
  using service::ForecastKindName;
  auto router = std::make_unique<Router>(
      RouterOptions{options.max_body_bytes, options.write_token, options.read_token,
                    service->options().overload_retry_after_s},
      &service->metrics());
  // The handlers' context lives as long as the router (captured by value in a shared_ptr).
  auto context = std::make_shared<const Context>(Context{service, options});
  const Context* s = context.get();
  router->KeepAlive(context);
  Router& r = *router;
  const std::string h = "/api/v1/houses/{house}";
  r.Add("GET", "/api/v1/health", Access::kPublic, [s](auto&, auto&) { return Health(*s); });
  // The API's description holds no house data: open like the dashboard's files.
  r.Add("GET", "/openapi.json", Access::kPublic, [](auto&, auto&) { return OpenApi(); });
  r.Add("GET", "/metrics", Access::kRead, [s](auto&, auto&) { return MetricsText(*s); });
  // The dashboard's page and files hold no house data and must load without a token: with
  // a read token configured, the page asks for it and sends it with its API reads.
  r.Add("GET", "/", Access::kPublic, [s](auto&, auto&) { return Dashboard(*s); });
  r.Add("GET", "/static/{path+}", Access::kPublic,
        [s](auto&, const PathParams& p) { return StaticFile(*s, p.at("path")); });
  r.Add("GET", "/vendor/uplot/{path+}", Access::kPublic,
        [s](auto&, const PathParams& p) { return VendorFile(*s, p.at("path")); });
  r.Add("GET", "/api/v1/houses", Access::kRead, [s](auto&, auto&) { return ListHouses(*s); });
  r.Add("POST", "/api/v1/houses", Access::kWrite,
        [s](const Request& q, auto&) { return CreateHouse(*s, q); });
  r.Add("GET", h, Access::kRead, [s](auto&, const PathParams& p) { return GetHouse(*s, p); });
  r.Add("PUT", h, Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PutHouse(*s, q, p); });
  r.Add("DELETE", h, Access::kWrite,
        [s](auto&, const PathParams& p) { return DeleteHouse(*s, p); });
  r.Add("GET", h + "/references", Access::kRead,
        [s](auto&, const PathParams& p) { return GetReferences(*s, p); });
  r.Add("PUT", h + "/references", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PutReferences(*s, q, p); });
  r.Add("GET", h + "/schedule", Access::kRead,
        [s](auto&, const PathParams& p) { return GetSchedule(*s, p); });
  r.Add("PUT", h + "/schedule", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PutSchedule(*s, q, p); });
  r.Add("PUT", h + "/away", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PutAway(*s, q, p); });
  r.Add("DELETE", h + "/away", Access::kWrite,
        [s](auto&, const PathParams& p) { return DeleteAway(*s, p); });
  r.Add("GET", h + "/grid-limits", Access::kRead,
        [s](auto&, const PathParams& p) { return GetGridLimits(*s, p); });
  r.Add("PUT", h + "/grid-limits", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PutGridLimits(*s, q, p); });
  r.Add("POST", h + "/measurements", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PostMeasurements(*s, q, p); });
  for (ForecastKind kind : {ForecastKind::kWeather, ForecastKind::kPrices, ForecastKind::kPv}) {
    const std::string path = h + "/forecasts/" + ForecastKindName(kind);
    r.Add("PUT", path, Access::kWrite,
          [s, kind](const Request& q, const PathParams& p) { return PutForecast(*s, q, p, kind); });
    r.Add("GET", path, Access::kRead,
          [s, kind](const Request& q, const PathParams& p) { return GetForecast(*s, q, p, kind); });
  }
  r.Add("GET", h + "/setpoints", Access::kRead,
        [s](auto&, const PathParams& p) { return GetSetpoints(*s, p); });
  r.Add("GET", h + "/budget", Access::kRead,
        [s](auto&, const PathParams& p) { return GetBudget(*s, p); });
  r.Add("GET", h + "/state", Access::kRead,
        [s](auto&, const PathParams& p) { return GetState(*s, p); });
  r.Add("DELETE", h + "/measurements", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return DeleteMeasurements(*s, q, p); });
  r.Add("POST", h + "/clock/rewind", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PostClockRewind(*s, q, p); });
  r.Add("POST", h + "/control/step", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PostControlStep(*s, q, p); });
  r.Add("GET", h + "/history", Access::kRead,
        [s](const Request& q, const PathParams& p) { return GetHistory(*s, q, p); });
  r.Add("GET", h + "/history/series", Access::kRead,
        [s](auto&, const PathParams& p) { return GetSeriesNames(*s, p); });
  r.Add("GET", h + "/kpis", Access::kRead,
        [s](const Request& q, const PathParams& p) { return GetKpis(*s, q, p); });
  // Model versions, fits and mode (docs/identification.md).
  r.Add("GET", h + "/model", Access::kRead,
        [s](auto&, const PathParams& p) { return GetModel(*s, p); });
  r.Add("POST", h + "/model/fits", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PostModelFit(*s, q, p); });
  r.Add("GET", h + "/model/fits", Access::kRead,
        [s](auto&, const PathParams& p) { return ListModelFits(*s, p); });
  r.Add("GET", h + "/model/fits/{job}", Access::kRead,
        [s](auto&, const PathParams& p) { return GetModelFit(*s, p); });
  r.Add("DELETE", h + "/model/fits/{job}", Access::kWrite,
        [s](auto&, const PathParams& p) { return DeleteModelFit(*s, p); });
  r.Add("GET", h + "/model/versions", Access::kRead,
        [s](auto&, const PathParams& p) { return ListModelVersions(*s, p); });
  r.Add("GET", h + "/model/versions/{version}", Access::kRead,
        [s](auto&, const PathParams& p) { return GetModelVersion(*s, p); });
  r.Add("PUT", h + "/model/active", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PutModelActive(*s, q, p); });
  r.Add("GET", h + "/model/excitation", Access::kRead,
        [s](auto&, const PathParams& p) { return GetExcitation(*s, p); });
  r.Add("POST", h + "/model/excitation", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PostExcitation(*s, q, p); });
  r.Add("DELETE", h + "/model/excitation", Access::kWrite,
        [s](auto&, const PathParams& p) { return DeleteExcitation(*s, p); });
  r.Add("GET", h + "/mode", Access::kRead,
        [s](auto&, const PathParams& p) { return GetMode(*s, p); });
  r.Add("PUT", h + "/mode", Access::kWrite,
        [s](const Request& q, const PathParams& p) { return PutMode(*s, q, p); });
  // Forecast sources and the MQTT bridge's status (docs/home-automation.md).
  AddAutomationRoutes(&r, s);
  return router;
}

}  // namespace heatmpc::api
