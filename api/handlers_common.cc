#include "api/handlers.h"
#include "core/common/time.h"

namespace heatmpc::api::handlers {

std::shared_ptr<HouseRuntime> FindHouse(const Context& c, const PathParams& params,
                                        Response* response) {
  const std::string& id = params.at("house");
  auto house = c.service->Find(id);
  if (!house) *response = ErrorResponse({404, "unknown_house", "no house '" + id + "'", ""});
  return house;
}

bool QueryTime(const Request& request, const std::string& name, int64_t default_s, int64_t* out,
               Response* response) {
  auto it = request.query.find(name);
  if (it == request.query.end() || it->second.empty()) {
    *out = default_s;
    return true;
  }
  auto t = ParseTime(it->second);
  if (!t) {
    *response = ErrorResponse({422, "bad_time",
                               "query parameter '" + name +
                                   "' is not an ISO-8601 time with Z or "
                                   "an offset: '" +
                                   it->second + "'",
                               name});
    return false;
  }
  *out = *t;
  return true;
}

}  // namespace heatmpc::api::handlers
