// The whole REST request path in process (api::Router over a Service with the default
// house and the fake engine; no sockets): the input's first line is "METHOD TARGET" with
// the target's query string decoded as the HTTP adapter has it, the rest is the body. The
// request carries the write token and a JSON content type. No request may answer 500 (an
// internal error is a bug whatever was sent), and a JSON answer must be JSON.

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "tests/fuzz/fuzz_support.h"

namespace {

// %XX and '+' as in a URL's query (cpp-httplib decodes them before the router sees them).
std::string Decode(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    auto hex = [](char c) -> int {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      return -1;
    };
    if (text[i] == '%' && i + 2 < text.size() && hex(text[i + 1]) >= 0 && hex(text[i + 2]) >= 0) {
      out += static_cast<char>(hex(text[i + 1]) * 16 + hex(text[i + 2]));
      i += 2;
    } else if (text[i] == '+') {
      out += ' ';
    } else {
      out += text[i];
    }
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string line, body;
  heatmpc::fuzz::SplitFirstLine(heatmpc::fuzz::Text(data, size), &line, &body);
  heatmpc::api::Request request;
  const size_t space = line.find(' ');
  request.method = line.substr(0, space);
  const std::string target = space == std::string::npos ? "/" : line.substr(space + 1);
  const size_t q = target.find('?');
  request.path = target.substr(0, q);
  if (q != std::string::npos) {
    const std::string query = target.substr(q + 1);
    size_t start = 0;
    while (start <= query.size()) {
      size_t end = query.find('&', start);
      if (end == std::string::npos) end = query.size();
      const std::string pair = query.substr(start, end - start);
      const size_t eq = pair.find('=');
      if (!pair.empty()) {
        request.query[Decode(pair.substr(0, eq))] =
            eq == std::string::npos ? "" : Decode(pair.substr(eq + 1));
      }
      start = end + 1;
    }
  }
  request.body = body;
  request.headers["content-type"] = "application/json";
  request.headers["authorization"] = "Bearer secret";
  request.remote_address = "127.0.0.1";

  heatmpc::fuzz::ServiceHarness& harness = heatmpc::fuzz::ServiceHarness::Next();
  const heatmpc::api::Response response = harness.router().Handle(request);
  if (response.status >= 500 && response.status != 503) {
    heatmpc::fuzz::Finding("HTTP " + std::to_string(response.status) + " for " + request.method +
                           " " + target + ": " + response.body);
  }
  if (response.content_type.rfind("application/json", 0) == 0 && !response.body.empty() &&
      !nlohmann::json::accept(response.body)) {
    heatmpc::fuzz::Finding("a JSON answer that is not JSON for " + request.method + " " + target);
  }
  return 0;
}
