#include "api/http_types.h"

#include <cctype>
#include <nlohmann/json.hpp>

namespace heatmpc::api {

Response ErrorResponse(const ApiError& error) {
  nlohmann::json detail = {{"code", error.code}, {"message", error.message}};
  detail["field"] = error.field.empty() ? nlohmann::json(nullptr) : nlohmann::json(error.field);
  Response response;
  response.status = error.status;
  // Replace, never throw: a message may quote what the client sent.
  response.body = nlohmann::json{{"error", detail}}.dump(-1, ' ', false,
                                                         nlohmann::json::error_handler_t::replace);
  if (error.status == 401) response.headers["WWW-Authenticate"] = "Bearer";
  return response;
}

ApiError ErrorFromStatus(const Status& s) {
  int http = 500;
  const char* code = "internal";
  switch (s.code()) {
    case StatusCode::kOk:
      break;
    case StatusCode::kInvalidArgument:
    case StatusCode::kOutOfRange:
      http = 422;
      code = "invalid";
      break;
    case StatusCode::kMalformed:
      http = 400;
      code = "malformed";
      break;
    case StatusCode::kNotFound:
      http = 404;
      code = "not_found";
      break;
    case StatusCode::kFailedPrecondition:
      http = 409;
      code = "conflict";
      break;
    case StatusCode::kResourceExhausted:
      http = 413;
      code = "too_large";
      break;
    case StatusCode::kUnavailable:
      // 507 Insufficient Storage: the database is full (db/statement.cc); 503 otherwise.
      http = s.reason() == "storage_full" ? 507 : 503;
      code = "unavailable";
      break;
    case StatusCode::kInternal:
      break;
  }
  return ApiError{http, s.reason().empty() ? code : s.reason(), s.message(), s.field()};
}

Response StatusResponse(const Status& status) { return ErrorResponse(ErrorFromStatus(status)); }

bool CheckJsonContentType(const std::string& content_type, ApiError* error) {
  std::string type = content_type.substr(0, content_type.find(';'));
  while (!type.empty() && type.back() == ' ') type.pop_back();
  for (char& c : type) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (type == "application/json") return true;
  *error = ApiError{415, "unsupported_media_type",
                    "Content-Type must be application/json, got '" + content_type + "'", ""};
  return false;
}

Response JsonResponse(std::string body, int status) {
  Response response;
  response.status = status;
  response.body = std::move(body);
  return response;
}

}  // namespace heatmpc::api
