#pragma once
// The HTTP request and response as the API layer sees them, independent of the HTTP
// library (server/ adapts cpp-httplib to these), so routing and handlers are unit-tested
// without sockets.

#include <map>
#include <string>

#include "core/common/status.h"

namespace heatmpc::api {

struct Request {
  std::string method;  // "GET", "POST", ...
  std::string path;    // without the query string
  std::map<std::string, std::string> query;
  std::map<std::string, std::string> headers;  // names lower-case
  std::string body;
  std::string remote_address;

  std::string Header(const std::string& lower_case_name) const {
    auto it = headers.find(lower_case_name);
    return it == headers.end() ? std::string() : it->second;
  }
};

struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::map<std::string, std::string> headers;
};

// The REST error (docs/api.md, "Errors"): status and {"error": {"code", "message", "field"}}.
struct ApiError {
  int status = 500;
  std::string code;
  std::string message;
  std::string field;  // JSON pointer into the request, or "" when no single field is to blame
};

Response ErrorResponse(const ApiError& error);
// The one mapping from the service's Status to HTTP (docs/api.md, "Errors"): kInvalidArgument
// and kOutOfRange 422, kMalformed 400, kNotFound 404, kFailedPrecondition 409,
// kResourceExhausted 413, kUnavailable 503, kInternal 500. The error code is the status's
// reason (or one named for its code) and the field its field().
ApiError ErrorFromStatus(const Status& status);
Response StatusResponse(const Status& status);
// 415 unless the content type is application/json (parameters such as charset allowed).
bool CheckJsonContentType(const std::string& content_type, ApiError* error);
// A JSON body (already serialised) with status 200 unless given.
Response JsonResponse(std::string body, int status = 200);

}  // namespace heatmpc::api
