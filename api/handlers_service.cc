// Health, OpenAPI, metrics and the dashboard files.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "api/handlers.h"
#include "api/health.h"
#include "api/openapi.h"
#include "service/automation.h"

namespace heatmpc::api::handlers {
namespace {

namespace fs = std::filesystem;

std::string ContentTypeFor(const fs::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json" || ext == ".map") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

bool ReadFile(const fs::path& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream text;
  text << in.rdbuf();
  *out = text.str();
  return true;
}

Response NotFoundFile(const std::string& relative) {
  return ErrorResponse({404, "not_found", "no such file: " + relative, ""});
}

}  // namespace

Response Health(const Context& c) {
  std::string body = HealthJson(c.service->options().version, c.service->uptime_s());
  if (c.options.automation) {  // the MQTT bridge and forecast fetchers (service/automation.h)
    nlohmann::json health = nlohmann::json::parse(body);
    health["automation"] = c.options.automation->HealthJson();
    body = health.dump();
  }
  return JsonResponse(std::move(body));
}

Response OpenApi() { return JsonResponse(OpenApiDocument().dump(2)); }

Response MetricsText(const Context& c) {
  std::string text = c.service->metrics().Text();
  const int64_t now_s = c.service->options().now_s();
  text +=
      "# HELP heatmpc_house_last_step_age_seconds Wall time since the house's last control step.\n";
  text += "# TYPE heatmpc_house_last_step_age_seconds gauge\n";
  std::string steps =
      "# HELP heatmpc_house_steps_total Control steps run since the server started.\n"
      "# TYPE heatmpc_house_steps_total counter\n";
  for (const auto& house : c.service->Houses()) {
    auto snapshot = house->snapshot();
    const std::string label = "{house=\"" + house->house().id + "\"}";
    if (snapshot->last_step_wall_s > 0) {
      text += "heatmpc_house_last_step_age_seconds" + label + " " +
              std::to_string(now_s - snapshot->last_step_wall_s) + "\n";
    }
    steps += "heatmpc_house_steps_total" + label + " " + std::to_string(snapshot->steps_run) + "\n";
  }
  text += steps;
  text +=
      "# HELP heatmpc_control_steps_queued Control steps waiting for a worker (writes that would "
      "step are refused with 503 overloaded from --max-queued-steps on).\n"
      "# TYPE heatmpc_control_steps_queued gauge\n"
      "heatmpc_control_steps_queued " +
      std::to_string(c.service->queued_steps()) + "\n";
  if (c.options.automation) text += c.options.automation->MetricsText();
  text += "# HELP heatmpc_houses Houses served.\n# TYPE heatmpc_houses gauge\nheatmpc_houses " +
          std::to_string(c.service->Houses().size()) + "\n";
  Response response;
  response.content_type = "text/plain; version=0.0.4; charset=utf-8";
  response.body = std::move(text);
  return response;
}

Response Dashboard(const Context& c) {
  Response response;
  response.content_type = "text/html; charset=utf-8";
  const std::string& dir = c.options.web_static_dir;
  if (!dir.empty() && ReadFile(fs::path(dir) / "index.html", &response.body)) return response;
  response.body =
      "<!doctype html><html><head><meta charset=\"utf-8\"><title>heatmpc</title></head><body>"
      "<h1>heatmpc</h1><p>The dashboard is not built yet (no web-static/index.html). The API "
      "is here: <a href=\"/openapi.json\">/openapi.json</a>, <a href=\"/api/v1/houses\">"
      "/api/v1/houses</a>, <a href=\"/metrics\">/metrics</a>.</p></body></html>\n";
  return response;
}

namespace {
// A file below dir, never outside it.
Response FileBelow(const std::string& dir, const std::string& relative) {
  if (dir.empty() || relative.find('\0') != std::string::npos ||
      relative.find('\\') != std::string::npos) {
    return NotFoundFile(relative);
  }
  // Refuse any ".." segment outright, then check the resolved path stays inside the root
  // (symbolic links included).
  const fs::path rel(relative);
  for (const fs::path& part : rel) {
    if (part == ".." || part == ".") return NotFoundFile(relative);
  }
  if (rel.is_absolute()) return NotFoundFile(relative);
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(fs::path(dir), ec);
  if (ec) return NotFoundFile(relative);
  const fs::path full = fs::weakly_canonical(root / rel, ec);
  if (ec) return NotFoundFile(relative);
  const std::string root_text = root.string() + "/";
  if (full.string().compare(0, root_text.size(), root_text) != 0) return NotFoundFile(relative);
  if (!fs::is_regular_file(full, ec)) return NotFoundFile(relative);
  Response response;
  if (!ReadFile(full, &response.body)) return NotFoundFile(relative);
  response.content_type = ContentTypeFor(full);
  return response;
}

}  // namespace

Response StaticFile(const Context& c, const std::string& relative) {
  return FileBelow(c.options.web_static_dir, relative);
}

Response VendorFile(const Context& c, const std::string& relative) {
  return FileBelow(c.options.vendor_uplot_dir, relative);
}

}  // namespace heatmpc::api::handlers
