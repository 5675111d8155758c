#pragma once
// Binds cpp-httplib to the API router: every method and path goes through
// api::Router::Handle, so the router's table is all the server serves.

#include <httplib.h>

#include <functional>
#include <string>

#include "api/router.h"

namespace heatmpc::cli {

struct HttpOptions {
  int threads = 8;         // HTTP worker threads (reads never wait for solves)
  int read_timeout_s = 5;  // a client that sends nothing for this long is dropped
  int write_timeout_s = 5;
  int keep_alive_timeout_s = 5;
  size_t max_body_bytes = 1 << 20;  // also enforced by the router
};

// access_log(method, path, status, latency_ms) is called after every request.
void BindRouter(
    httplib::Server* server, const api::Router* router, const HttpOptions& options,
    std::function<void(const std::string&, const std::string&, int, double)> access_log);

}  // namespace heatmpc::cli
