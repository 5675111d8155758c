// Setpoints, budget and state: served from the published snapshot, never waiting for a
// control step in progress (API.md; issue 5, "reads never wait for a solve").
#include "api/handlers.h"
#include "api/json_output.h"

namespace heatmpc::api::handlers {

Response GetSetpoints(Service* service, const PathParams& params) {
  Response response;
  auto house = FindHouse(service, params, &response);
  if (!house) return response;
  return JsonResponse(SetpointsJson(*house->snapshot(), house->house()).dump());
}

Response GetBudget(Service* service, const PathParams& params) {
  Response response;
  auto house = FindHouse(service, params, &response);
  if (!house) return response;
  return JsonResponse(BudgetJson(house->snapshot()->plan).dump());
}

Response GetState(Service* service, const PathParams& params) {
  Response response;
  auto house = FindHouse(service, params, &response);
  if (!house) return response;
  return JsonResponse(StateJson(*house->snapshot(), house->house()).dump());
}

}  // namespace heatmpc::api::handlers
