// Forecast-source settings and the automation adapters' status.
#include "api/handlers_automation.h"

#include "core/common/time.h"
#include "core/io/house_file.h"
#include "service/automation.h"
#include "service/wire_input.h"

namespace heatmpc::api {
namespace {

using nlohmann::json;
using service::Automation;
using service::FetchReportJson;
using service::MqttReport;

json SourcesJson(const Automation& a, const HouseConfig& house) {
  json status = json::object();
  const ForecastSourcesConfig config = a.Effective(house);
  for (const char* kind : {"prices", "weather"}) {
    auto report = a.Fetch(house.id, kind);
    status[kind] = report ? FetchReportJson(*report) : json(nullptr);
  }
  return {{"origin", a.Origin(house.id)},
          {"settings", json::parse(ForecastSourcesToJson(config))},
          {"status", status}};
}

Response GetSources(const Context& c, const Automation& a, const PathParams& params) {
  Response response;
  auto house = handlers::FindHouse(c, params, &response);
  if (!house) return response;
  return JsonResponse(SourcesJson(a, house->house()).dump());
}

Response PutSources(const Context& c, Automation* a, const Request& request,
                    const PathParams& params) {
  Response response;
  auto house = handlers::FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = service::ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  ForecastSourcesConfig config;
  FieldProblems problems = ParseForecastSourcesJson(request.body, &config);
  if (!problems.empty()) {
    return ErrorResponse({422, "invalid", problems.front().message, problems.front().path});
  }
  if (Status s = a->Put(house->house().id, config, c.service->options().now_s()); !s.ok()) {
    return StatusResponse(s);
  }
  house->SetTariffs(config.tariffs);  // uploads, the plan's export prices and the KPIs
  return JsonResponse(SourcesJson(*a, house->house()).dump());
}

Response GetAutomation(const Automation& a) {
  const MqttReport m = a.Mqtt();
  json mqtt = {{"enabled", m.enabled},
               {"connected", m.connected},
               {"broker", m.broker},
               {"connects_total", m.connects_total},
               {"disconnects_total", m.disconnects_total},
               {"messages_received_total", m.messages_received_total},
               {"commands_accepted_total", m.commands_accepted_total},
               {"commands_rejected_total", m.commands_rejected_total},
               {"publishes_total", m.publishes_total},
               {"last_connect", m.last_connect_s > 0 ? json(FormatTime(m.last_connect_s)) : json()},
               {"last_error", m.last_error.empty() ? json(nullptr) : json(m.last_error)}};
  json health = a.HealthJson();
  return JsonResponse(json{{"mqtt", mqtt}, {"forecast_fetch", health["forecast_fetch"]}}.dump());
}

}  // namespace

void AddAutomationRoutes(Router* router, const Context* c) {
  std::shared_ptr<Automation> a = c->options.automation;
  if (!a) a = std::make_shared<Automation>(c->service->store());
  router->KeepAlive(a);
  Automation* automation = a.get();
  const std::string h = "/api/v1/houses/{house}";
  router->Add(
      "GET", h + "/forecast-sources", Access::kRead,
      [c, automation](auto&, const PathParams& p) { return GetSources(*c, *automation, p); });
  router->Add("PUT", h + "/forecast-sources", Access::kWrite,
              [c, automation](const Request& q, const PathParams& p) {
                return PutSources(*c, automation, q, p);
              });
  router->Add("GET", "/api/v1/automation", Access::kRead,
              [automation](auto&, auto&) { return GetAutomation(*automation); });
}

}  // namespace heatmpc::api
