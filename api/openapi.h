#pragma once
// The OpenAPI 3 document served at /openapi.json: every route the Router registers, with
// fields, units and errors. tests/api/openapi_test.cc keeps it and the routes in step.

#include <nlohmann/json.hpp>

namespace heatmpc::api {

nlohmann::json OpenApiDocument();
// The model-version, fit and mode paths (api/openapi_model.cc).
void AddModelOpenApi(nlohmann::json* paths);

}  // namespace heatmpc::api
