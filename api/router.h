#pragma once
// Routing of API requests: path templates ("/api/v1/houses/{house}/setpoints"), access
// rules (public, read, write), limits that hold for every route (body size, content type),
// the error shape, and request metrics. The route table is the single source of truth the
// HTTP adapter dispatches through and the OpenAPI test compares with /openapi.json.
//
// Thread-safety: Add before serving; Handle may then run on any number of threads.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "api/http_types.h"
#include "service/metrics.h"

namespace heatmpc::api {

enum class Access {
  kPublic,  // no token ever (health)
  kRead,    // open unless a read token is configured
  kWrite,   // the write token, always
};

using PathParams = std::map<std::string, std::string>;
using Handler = std::function<Response(const Request&, const PathParams&)>;

struct Route {
  std::string method;
  std::string pattern;  // "{name}" matches one segment; a final "{name+}" the rest
  Access access = Access::kRead;
  Handler handler;
};

struct RouterOptions {
  size_t max_body_bytes = 1 << 20;
  std::string write_token;
  std::string read_token;
  // Every 503 (overload, a resource unavailable) tells the client when to try again, s.
  int retry_after_s = 5;
};

class Router {
 public:
  Router(RouterOptions options, service::Metrics* metrics);
  void Add(const std::string& method, const std::string& pattern, Access access, Handler handler);
  Response Handle(const Request& request) const;
  const std::vector<Route>& routes() const { return routes_; }
  // Keeps what the handlers refer to alive as long as the router.
  void KeepAlive(std::shared_ptr<const void> owned) { owned_.push_back(std::move(owned)); }

 private:
  // Why the request may not use the route (token missing, not this server's, or a
  // read token used for a write: 401 as docs/api.md has it, code read_only_token), or nullopt
  // when it may.
  std::optional<ApiError> Refusal(const Request& request, Access access) const;
  RouterOptions options_;
  service::Metrics* metrics_;
  std::vector<Route> routes_;
  std::vector<std::shared_ptr<const void>> owned_;
};

// True when pattern matches path; fills params. Exposed for tests.
bool MatchPattern(const std::string& pattern, const std::string& path, PathParams* params);
// Constant-time comparison of a presented token with the expected one.
bool TokensEqual(const std::string& presented, const std::string& expected);

}  // namespace heatmpc::api
