#pragma once
// GET /api/v1/health body (docs/api.md, "Service").

#include <string>

namespace heatmpc::api {

std::string HealthJson(const std::string& version, double uptime_s);

}  // namespace heatmpc::api
