#pragma once
// Route handlers, grouped by file (internal to api/). Each takes the service and returns
// the response; none keeps state of its own.

#include "api/api_options.h"
#include "api/router.h"
#include "service/service.h"

namespace heatmpc::api {

// What every handler works with: the service and the HTTP settings.
struct Context {
  service::Service* service = nullptr;
  ApiOptions options;
};

}  // namespace heatmpc::api

namespace heatmpc::api::handlers {

using service::ForecastKind;
using service::HouseRuntime;

// Looks up params["house"]; on failure *response is the 404.
std::shared_ptr<HouseRuntime> FindHouse(const Context& c, const PathParams& params,
                                        Response* response);
// Query time parameter; default when absent. False with *response 422 when malformed.
bool QueryTime(const Request& request, const std::string& name, int64_t default_s, int64_t* out,
               Response* response);

Response Health(const Context& c);
Response OpenApi();
Response MetricsText(const Context& c);
Response Dashboard(const Context& c);
Response StaticFile(const Context& c, const std::string& relative_path);
Response VendorFile(const Context& c, const std::string& relative_path);

Response ListHouses(const Context& c);
Response GetHouse(const Context& c, const PathParams& params);
Response CreateHouse(const Context& c, const Request& request);
Response PutHouse(const Context& c, const Request& request, const PathParams& params);
Response DeleteHouse(const Context& c, const PathParams& params);
Response GetReferences(const Context& c, const PathParams& params);
Response PutReferences(const Context& c, const Request& request, const PathParams& params);
Response GetSchedule(const Context& c, const PathParams& params);
Response PutSchedule(const Context& c, const Request& request, const PathParams& params);
Response PutAway(const Context& c, const Request& request, const PathParams& params);
Response DeleteAway(const Context& c, const PathParams& params);
Response GetGridLimits(const Context& c, const PathParams& params);
Response PutGridLimits(const Context& c, const Request& request, const PathParams& params);

Response PostMeasurements(const Context& c, const Request& request, const PathParams& params);
Response PutForecast(const Context& c, const Request& request, const PathParams& params,
                     ForecastKind kind);
Response GetForecast(const Context& c, const Request& request, const PathParams& params,
                     ForecastKind kind);
Response PostControlStep(const Context& c, const Request& request, const PathParams& params);
Response DeleteMeasurements(const Context& c, const Request& request, const PathParams& params);
Response PostClockRewind(const Context& c, const Request& request, const PathParams& params);

Response GetSetpoints(const Context& c, const PathParams& params);
Response GetBudget(const Context& c, const PathParams& params);
Response GetState(const Context& c, const PathParams& params);

Response GetHistory(const Context& c, const Request& request, const PathParams& params);
Response GetSeriesNames(const Context& c, const PathParams& params);
Response GetKpis(const Context& c, const Request& request, const PathParams& params);

Response PostModelFit(const Context& c, const Request& request, const PathParams& params);
Response ListModelFits(const Context& c, const PathParams& params);
Response GetModelFit(const Context& c, const PathParams& params);
Response DeleteModelFit(const Context& c, const PathParams& params);
Response GetModel(const Context& c, const PathParams& params);
Response ListModelVersions(const Context& c, const PathParams& params);
Response GetModelVersion(const Context& c, const PathParams& params);
Response PutModelActive(const Context& c, const Request& request, const PathParams& params);
Response GetMode(const Context& c, const PathParams& params);
Response GetExcitation(const Context& c, const PathParams& params);
Response PostExcitation(const Context& c, const Request& request, const PathParams& params);
Response DeleteExcitation(const Context& c, const PathParams& params);
Response PutMode(const Context& c, const Request& request, const PathParams& params);

}  // namespace heatmpc::api::handlers
