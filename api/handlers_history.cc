// History series (JSON or CSV) and KPIs.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

#include "api/handlers.h"
#include "core/common/time.h"
#include "service/history.h"
#include "service/series_catalogue.h"
#include "service/wire_output.h"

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

Response GetSeriesNames(const Context& c, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  json names = json::array(), catalogue = json::array();
  for (const service::SeriesInfo& s : service::SeriesCatalogue(house->house())) {
    names.push_back(s.name);
    catalogue.push_back({{"name", s.name},
                         {"unit", s.unit},
                         {"quantity", s.quantity},
                         {"label", s.label},
                         {"room", s.room_id.empty() ? json(nullptr) : json(s.room_id)},
                         {"origin", service::SeriesOriginName(s.origin)},
                         {"description", s.description},
                         {"held", s.held},
                         {"hold_s", s.hold_s},
                         {"advanced", s.advanced}});
  }
  return JsonResponse(json{{"series", names}, {"catalogue", catalogue}}.dump());
}

Response GetHistory(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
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
  const std::vector<service::SeriesInfo> catalogue = service::SeriesCatalogue(house->house());
  for (const std::string& name : names) {
    if (service::FindSeries(catalogue, name) == nullptr) {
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
  // The JSON body is written directly: a year of one series is 35 000 points, and a json
  // value per point cost most of the request's time.
  std::string body = "{\"series\":{";
  for (const std::string& name : names) {
    auto points = service::ReadSeries(c.service->store(), house->house(), name, from_s, to_s);
    if (!points.ok()) return StatusResponse(points.status());
    if (format == "csv") {
      char line[160];
      for (const db::SeriesPoint& p : *points) {
        std::snprintf(line, sizeof line, "%s,%s,%.10g\n", name.c_str(),
                      FormatTime(p.time_s).c_str(), p.value);
        csv += line;
      }
    } else {
      if (body.back() != '{') body += ',';
      body += json(name).dump() + ":[";
      body.reserve(body.size() + points->size() * 36);
      char number[32];
      for (size_t i = 0; i < points->size(); ++i) {
        const db::SeriesPoint& p = (*points)[i];
        body += i ? ",[\"" : "[\"";
        body += FormatTime(p.time_s);
        body += "\",";
        if (std::isfinite(p.value)) {
          // Shortest text that reads back as the same double, as nlohmann::json writes it.
          const auto end = std::to_chars(number, number + sizeof number, p.value).ptr;
          body.append(number, end);
        } else {
          body += "null";
        }
        body += ']';
      }
      body += ']';
    }
  }
  body += "}}";
  if (format == "csv") {
    response = Response();
    response.content_type = "text/csv; charset=utf-8";
    response.body = std::move(csv);
    return response;
  }
  return JsonResponse(std::move(body));
}

Response GetKpis(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  int64_t from_s = 0, to_s = 0;
  if (!Window(request, &from_s, &to_s, &response)) return response;
  // An open end is the house's stored history, not the whole of time.
  auto span = c.service->store()->samples().SeriesTimeSpan(house->house().id);
  if (!span.ok()) return StatusResponse(span.status());
  if (*span) {
    if (request.query.count("from") == 0) from_s = std::max(from_s, (*span)->first);
    if (request.query.count("to") == 0) {
      to_s = (*span)->second + static_cast<int64_t>(house->house().comfort_mpc.sample_time_s);
    }
  } else if (request.query.count("from") == 0 || request.query.count("to") == 0) {
    from_s = to_s = 0;  // no history: an empty window
  }
  const double hold_max_s = 2.0 * house->house().comfort_mpc.sample_time_s;
  auto kpis = service::ComputeKpis(c.service->store(), house->HouseWithTariffs(), from_s, to_s,
                                   c.service->options().comfort_band_k, hold_max_s);
  if (!kpis.ok()) return StatusResponse(kpis.status());
  json body = service::KpisJson(*kpis, house->house());
  body["from"] = FormatTime(from_s);
  body["to"] = FormatTime(to_s);
  return JsonResponse(body.dump());
}

}  // namespace heatmpc::api::handlers
