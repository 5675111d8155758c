#pragma once
// The HTTP request and response as the API layer sees them, independent of the HTTP
// library (server/ adapts cpp-httplib to these), so routing and handlers are unit-tested
// without sockets.

#include <map>
#include <string>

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

// The API.md error: status and {"error": {"code", "message", "field"}}.
struct ApiError {
  int status = 500;
  std::string code;
  std::string message;
  std::string field;  // JSON pointer into the request, or "" when no single field is to blame
};

Response ErrorResponse(const ApiError& error);
// A JSON body (already serialised) with status 200 unless given.
Response JsonResponse(std::string body, int status = 200);

}  // namespace heatmpc::api
