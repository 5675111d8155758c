#include "api/http_types.h"

#include <nlohmann/json.hpp>

namespace heatmpc::api {

Response ErrorResponse(const ApiError& error) {
  nlohmann::json detail = {{"code", error.code}, {"message", error.message}};
  detail["field"] = error.field.empty() ? nlohmann::json(nullptr) : nlohmann::json(error.field);
  Response response;
  response.status = error.status;
  response.body = nlohmann::json{{"error", detail}}.dump();
  if (error.status == 401) response.headers["WWW-Authenticate"] = "Bearer";
  return response;
}

Response JsonResponse(std::string body, int status) {
  Response response;
  response.status = status;
  response.body = std::move(body);
  return response;
}

}  // namespace heatmpc::api
