#include "api/router.h"

#include <chrono>
#include <exception>

namespace heatmpc::api {
namespace {

std::vector<std::string> Split(const std::string& path) {
  std::vector<std::string> parts;
  size_t start = 1;
  if (path.empty() || path[0] != '/') return {"\x01"};  // never matches
  while (start <= path.size()) {
    size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    parts.push_back(path.substr(start, end - start));
    start = end + 1;
  }
  return parts;
}

}  // namespace

bool MatchPattern(const std::string& pattern, const std::string& path, PathParams* params) {
  const std::vector<std::string> want = Split(pattern), got = Split(path);
  params->clear();
  for (size_t i = 0; i < want.size(); ++i) {
    const std::string& w = want[i];
    const bool is_param = w.size() > 2 && w.front() == '{' && w.back() == '}';
    if (is_param && w[w.size() - 2] == '+') {
      if (i >= got.size()) return false;
      std::string rest;
      for (size_t j = i; j < got.size(); ++j) rest += (j > i ? "/" : "") + got[j];
      if (rest.empty()) return false;
      (*params)[w.substr(1, w.size() - 3)] = rest;
      return true;
    }
    if (i >= got.size()) return false;
    if (is_param) {
      if (got[i].empty()) return false;
      (*params)[w.substr(1, w.size() - 2)] = got[i];
    } else if (w != got[i]) {
      return false;
    }
  }
  return want.size() == got.size();
}

bool TokensEqual(const std::string& presented, const std::string& expected) {
  // Time depends only on the expected token's length, never on where the first
  // difference is.
  if (expected.empty()) return false;
  unsigned char diff = presented.size() == expected.size() ? 0 : 1;
  for (size_t i = 0; i < expected.size(); ++i) {
    const unsigned char p = i < presented.size() ? static_cast<unsigned char>(presented[i]) : 0;
    diff |= static_cast<unsigned char>(p ^ static_cast<unsigned char>(expected[i]));
  }
  return diff == 0;
}

Router::Router(RouterOptions options, service::Metrics* metrics)
    : options_(std::move(options)), metrics_(metrics) {}

void Router::Add(const std::string& method, const std::string& pattern, Access access,
                 Handler handler) {
  routes_.push_back({method, pattern, access, std::move(handler)});
}

std::optional<ApiError> Router::Refusal(const Request& request, Access access) const {
  if (access == Access::kPublic) return std::nullopt;
  if (access == Access::kRead && options_.read_token.empty()) return std::nullopt;
  const std::string header = request.Header("authorization");
  const std::string prefix = "Bearer ";
  if (header.size() <= prefix.size() || header.compare(0, prefix.size(), prefix) != 0) {
    return ApiError{401, "token_missing",
                    access == Access::kWrite ? "changes need the write token"
                                             : "reading this server needs a token",
                    ""};
  }
  const std::string token = header.substr(prefix.size());
  // Evaluate both comparisons so the time does not reveal which token matched.
  const bool write_ok = TokensEqual(token, options_.write_token);
  const bool read_ok = TokensEqual(token, options_.read_token);
  if (write_ok || (read_ok && access == Access::kRead)) return std::nullopt;
  if (read_ok) {
    return ApiError{401, "read_only_token",
                    "this token may read but not change anything: changes need the write token",
                    ""};
  }
  return ApiError{401, "token_refused", "the token is not this server's", ""};
}

Response Router::Handle(const Request& request) const {
  const auto start = std::chrono::steady_clock::now();
  const Route* route = nullptr;
  bool path_known = false;
  PathParams params;
  for (const Route& r : routes_) {
    PathParams p;
    if (!MatchPattern(r.pattern, request.path, &p)) continue;
    path_known = true;
    if (r.method == request.method || (request.method == "HEAD" && r.method == "GET")) {
      route = &r;
      params = std::move(p);
      break;
    }
  }
  Response response;
  if (route == nullptr) {
    response = path_known
                   ? ErrorResponse({405, "method_not_allowed",
                                    request.method + " is not allowed on " + request.path, ""})
                   : ErrorResponse({404, "not_found", "no such path: " + request.path, ""});
  } else if (std::optional<ApiError> refused = Refusal(request, route->access)) {
    response = ErrorResponse(*refused);
  } else if (request.body.size() > options_.max_body_bytes) {
    response = ErrorResponse({413, "body_too_large",
                              "the body has " + std::to_string(request.body.size()) +
                                  " bytes; the limit is " + std::to_string(options_.max_body_bytes),
                              ""});
  } else {
    ApiError error;
    // An empty body has no type to check: clients send a body-less POST without one
    // (the handler decides whether the request needed fields).
    const bool has_body =
        (request.method == "POST" || request.method == "PUT") && !request.body.empty();
    if (has_body && !CheckJsonContentType(request.Header("content-type"), &error)) {
      response = ErrorResponse(error);
    } else {
      try {
        response = route->handler(request, params);
      } catch (const std::exception& e) {
        response = ErrorResponse({500, "internal", std::string("internal error: ") + e.what(), ""});
      }
    }
  }
  if (response.status == 503 && response.headers.count("Retry-After") == 0) {
    response.headers["Retry-After"] = std::to_string(options_.retry_after_s);
  }
  if (metrics_ != nullptr) {
    const double latency_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    metrics_->ObserveRequest(request.method, route ? route->pattern : "(unmatched)",
                             response.status, latency_s);
  }
  return response;
}

}  // namespace heatmpc::api
