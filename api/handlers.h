#pragma once
// Route handlers, grouped by file (internal to api/). Each takes the service and returns
// the response; none keeps state of its own.

#include "api/router.h"
#include "api/service.h"

namespace heatmpc::api::handlers {

// Looks up params["house"]; on failure *response is the 404.
std::shared_ptr<HouseRuntime> FindHouse(Service* service, const PathParams& params,
                                        Response* response);
// Query time parameter; default when absent. False with *response 422 when malformed.
bool QueryTime(const Request& request, const std::string& name, int64_t default_s, int64_t* out,
               Response* response);

Response Health(Service* service);
Response OpenApi();
Response MetricsText(Service* service);
Response Dashboard(Service* service);
Response StaticFile(Service* service, const std::string& relative_path);
Response VendorFile(Service* service, const std::string& relative_path);

Response ListHouses(Service* service);
Response GetHouse(Service* service, const PathParams& params);
Response CreateHouse(Service* service, const Request& request);
Response GetReferences(Service* service, const PathParams& params);
Response PutReferences(Service* service, const Request& request, const PathParams& params);

Response PostMeasurements(Service* service, const Request& request, const PathParams& params);
Response PutForecast(Service* service, const Request& request, const PathParams& params,
                     ForecastKind kind);
Response GetForecast(Service* service, const Request& request, const PathParams& params,
                     ForecastKind kind);
Response PostControlStep(Service* service, const Request& request, const PathParams& params);

Response GetSetpoints(Service* service, const PathParams& params);
Response GetBudget(Service* service, const PathParams& params);
Response GetState(Service* service, const PathParams& params);

Response GetHistory(Service* service, const Request& request, const PathParams& params);
Response GetSeriesNames(Service* service, const PathParams& params);
Response GetKpis(Service* service, const Request& request, const PathParams& params);

}  // namespace heatmpc::api::handlers
