#include "server/http_adapter.h"

#include <cctype>
#include <chrono>
#include <nlohmann/json.hpp>

namespace heatmpc::cli {

void BindRouter(
    httplib::Server* server, const api::Router* router, const HttpOptions& options,
    std::function<void(const std::string&, const std::string&, int, double)> access_log) {
  const int threads = options.threads;
  server->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  server->set_read_timeout(options.read_timeout_s, 0);
  server->set_write_timeout(options.write_timeout_s, 0);
  server->set_keep_alive_timeout(options.keep_alive_timeout_s);
  server->set_payload_max_length(options.max_body_bytes);
  // Headers and body go out in separate writes: without TCP_NODELAY, Nagle plus the
  // client's delayed ACK adds about 40 ms to every response.
  server->set_tcp_nodelay(true);
  // httplib closes a keep-alive connection after 5 requests by default; reconnecting under
  // load meets its short listen backlog and SYN retries (about 1 s). Keep connections.
  server->set_keep_alive_max_count(10000);
  auto handler = [router, access_log](const httplib::Request& req, httplib::Response& res) {
    const auto start = std::chrono::steady_clock::now();
    api::Request request;
    request.method = req.method;
    request.path = req.path;
    for (const auto& [name, value] : req.params) request.query[name] = value;
    for (const auto& [name, value] : req.headers) {
      std::string lower = name;
      for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      request.headers[lower] = value;
    }
    request.body = req.body;
    request.remote_address = req.remote_addr;
    api::Response response = router->Handle(request);
    res.status = response.status;
    for (const auto& [name, value] : response.headers) res.set_header(name, value);
    if (req.method == "HEAD") {
      res.set_header("Content-Type", response.content_type);
    } else {
      res.set_content(std::move(response.body), response.content_type.c_str());
    }
    if (access_log) {
      access_log(req.method, req.path, res.status,
                 std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count());
    }
  };
  // A POST or PUT with neither Content-Length nor Transfer-Encoding has an empty body
  // (RFC 9112, 6.3; curl -X POST sends one), but httplib answers it 400 before any handler
  // runs. Route it here, before httplib reads a body, with the empty body it has.
  server->set_pre_routing_handler([handler](const httplib::Request& req, httplib::Response& res) {
    const bool body_less = (req.method == "POST" || req.method == "PUT" || req.method == "PATCH") &&
                           !req.has_header("Content-Length") &&
                           !req.has_header("Transfer-Encoding");
    if (!body_less) return httplib::Server::HandlerResponse::Unhandled;
    handler(req, res);
    return httplib::Server::HandlerResponse::Handled;
  });
  const char* any = R"(/.*)";
  server->Get(any, handler);
  server->Post(any, handler);
  server->Put(any, handler);
  server->Delete(any, handler);
  server->Patch(any, handler);
  server->Options(any, handler);
  // Errors httplib answers itself (oversized bodies, bad request lines) get the REST error shape.
  server->set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    const char* code = res.status == 413   ? "body_too_large"
                       : res.status == 404 ? "not_found"
                                           : "bad_request";
    nlohmann::json body = {
        {"error",
         {{"code", code}, {"message", "HTTP " + std::to_string(res.status)}, {"field", nullptr}}}};
    res.set_content(body.dump(), "application/json");
  });
}

}  // namespace heatmpc::cli
