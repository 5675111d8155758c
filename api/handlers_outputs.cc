// Setpoints, budget and state: served from the published snapshot, never waiting for a
// control step in progress (docs/api.md; issue 5, "reads never wait for a solve").
#include "api/handlers.h"
#include "service/wire_output.h"

namespace heatmpc::api::handlers {

Response GetSetpoints(const Context& c, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  return JsonResponse(
      service::SetpointsJson(*house->snapshot(), house->house(), c.service->options().now_s())
          .dump());
}

Response GetBudget(const Context& c, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  const auto snapshot = house->snapshot();
  return JsonResponse(service::BudgetJson(snapshot->plan, snapshot->plan_computed_wall_s).dump());
}

Response GetState(const Context& c, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  return JsonResponse(service::StateJson(*house->snapshot(), house->house()).dump());
}

}  // namespace heatmpc::api::handlers
