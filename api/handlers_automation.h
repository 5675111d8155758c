#pragma once
// Routes of the home-automation adapters (docs/home-automation.md): a house's forecast
// sources (fetchers of day-ahead prices and weather, tariffs) and the adapters' status.
// Registered by BuildRouter; the OpenAPI paths are AddAutomationOpenApi's.

#include <nlohmann/json.hpp>

#include "api/handlers.h"

namespace heatmpc::api {

// GET and PUT /api/v1/houses/{house}/forecast-sources, GET /api/v1/automation. Uses
// c->options.automation, or an Automation of its own over the service's store when null
// (kept alive by the router).
void AddAutomationRoutes(Router* router, const Context* c);

// Adds the paths above to the OpenAPI document's "paths" object.
void AddAutomationOpenApi(nlohmann::json* paths);

}  // namespace heatmpc::api
