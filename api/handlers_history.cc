// History series (JSON or CSV) and KPIs.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

#include "api/handlers.h"
#include "api/history_query.h"
#include "core/common/time.h"

namespace heatmpc::api::handlers {
namespace {

using nlohmann::json;
constexpr size_t kMaxSeriesPerQuery = 64;

std::vector<std::string> SplitComma(const std::string& text) {
  std::vector<std::string> parts;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    if (end > start) parts.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return parts;
}

bool Window(const Request& request, int64_t* from_s, int64_t* to_s, Response* response) {
  if (!QueryTime(request, "from", 0, from_s, response) ||
      !QueryTime(request, "to", INT64_MAX, to_s, response)) {
    return false;
  }
  if (*to_s < *from_s) {
    *response = ErrorResponse({422, "invalid", "'to' is before 'from'", "to"});
    return false;
  }
  return true;
}

}  // namespace

Response GetSeriesNames(Service* service, const PathParams& params) {
  Response response;
  auto house = FindHouse(service, params, &response);
  if (!house) return response;
  return JsonResponse(json{{"series", house->SeriesNames()}}.dump());
}

Response GetHistory(Service* service, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(service, params, &response);
  if (!house) return response;
  auto it = request.query.find("series");
  if (it == request.query.end() || it->second.empty()) {
    return ErrorResponse({422, "missing",
                          "query parameter 'series' is required (comma-separated; see "
                          "history/series)",
                          "series"});
  }
  const std::vector<std::string> names = SplitComma(it->second);
  if (names.size() > kMaxSeriesPerQuery) {
    return ErrorResponse({422, "too_many_series",
                          "at most " + std::to_string(kMaxSeriesPerQuery) + " series per query",
                          "series"});
  }
  const std::vector<std::string> known_list = house->SeriesNames();
  const std::set<std::string> known(known_list.begin(), known_list.end());
  for (const std::string& name : names) {
    if (!known.count(name)) {
      return ErrorResponse({422, "unknown_series", "no series '" + name + "'", "series"});
    }
  }
  std::string format = "json";
  if (auto f = request.query.find("format"); f != request.query.end()) format = f->second;
  if (format != "json" && format != "csv") {
    return ErrorResponse({422, "invalid", "format must be json or csv", "format"});
  }
  int64_t from_s = 0, to_s = 0;
  if (!Window(request, &from_s, &to_s, &response)) return response;
  std::string csv = format == "csv" ? "series,time,value\n" : "";
  json series = json::object();
  for (const std::string& name : names) {
    auto points = ReadSeries(service->store(), house->house(), name, from_s, to_s);
    if (!points.ok()) return ErrorResponse({500, "storage_error", points.status().message(), ""});
    if (format == "csv") {
      char line[160];
      for (const db::SeriesPoint& p : *points) {
        std::snprintf(line, sizeof line, "%s,%s,%.10g\n", name.c_str(),
                      FormatTime(p.time_s).c_str(), p.value);
        csv += line;
      }
    } else {
      json list = json::array();
      for (const db::SeriesPoint& p : *points) list.push_back({FormatTime(p.time_s), p.value});
      series[name] = std::move(list);
    }
  }
  if (format == "csv") {
    response = Response();
    response.content_type = "text/csv; charset=utf-8";
    response.body = std::move(csv);
    return response;
  }
  return JsonResponse(json{{"series", series}}.dump());
}

Response GetKpis(Service* service, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(service, params, &response);
  if (!house) return response;
  int64_t from_s = 0, to_s = 0;
  if (!Window(request, &from_s, &to_s, &response)) return response;
  const double hold_max_s = 2.0 * house->house().comfort_mpc.sample_time_s;
  auto kpis = ComputeKpis(service->store(), house->house(), from_s, to_s,
                          service->options().comfort_band_k, hold_max_s);
  if (!kpis.ok()) return ErrorResponse({500, "storage_error", kpis.status().message(), ""});
  const Kpis& k = *kpis;
  return JsonResponse(json{{"comfort_rms_k", k.comfort_rms_k},
                           {"discomfort_kh", k.discomfort_kh},
                           {"energy_kwh", k.energy_kwh},
                           {"grid_energy_kwh", k.grid_energy_kwh},
                           {"cost_dkk", k.cost_dkk},
                           {"fallback_steps", k.fallback_steps},
                           {"room_samples", k.room_samples},
                           {"comfort_band_k", service->options().comfort_band_k}}
                          .dump());
}

}  // namespace heatmpc::api::handlers
