#pragma once
// Every endpoint of docs/api.md (and the additions documented in /openapi.json), registered on
// one Router bound to a Service.

#include <memory>

#include "api/api_options.h"
#include "api/router.h"
#include "service/service.h"

namespace heatmpc::api {

// The router keeps a copy of options; service must outlive it.
std::unique_ptr<Router> BuildRouter(service::Service* service, const ApiOptions& options);

}  // namespace heatmpc::api
