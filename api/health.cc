#include "api/health.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace heatmpc::api {

std::string HealthJson(const std::string& version, double uptime_s) {
  return nlohmann::json{{"status", "ok"},
                        {"version", version},
                        {"uptime_s", static_cast<long long>(std::floor(uptime_s))}}
      .dump();
}

}  // namespace heatmpc::api
