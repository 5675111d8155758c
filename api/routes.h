#pragma once
// Every endpoint of API.md (and the additions documented in /openapi.json), registered on
// one Router bound to a Service.

#include <memory>

#include "api/router.h"
#include "api/service.h"

namespace heatmpc::api {

std::unique_ptr<Router> BuildRouter(Service* service);

}  // namespace heatmpc::api
