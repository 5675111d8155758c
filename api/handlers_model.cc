// Model versions, fit jobs and the house's mode (docs/identification.md).
#include <nlohmann/json.hpp>

#include "api/handlers.h"
#include "core/common/time.h"
#include "service/wire_input.h"

namespace heatmpc::api::handlers {
namespace {

using nlohmann::json;

json TimeOrNull(int64_t t) { return t == 0 ? json(nullptr) : json(FormatTime(t)); }

json JobJson(const Context& c, const db::FitJobRecord& j) {
  json accepted = nullptr;
  if (j.version > 0) {
    auto v = c.service->ModelVersion(j.house_id, j.version);
    if (v.ok()) accepted = v->accepted;
  }
  return {{"id", j.id},
          {"house", j.house_id},
          {"state", j.state},
          {"requested_by", j.requested_by},
          {"from", FormatTime(j.from_s)},
          {"to", FormatTime(j.to_s)},
          {"created_at", TimeOrNull(j.created_at_s)},
          {"started_at", TimeOrNull(j.started_at_s)},
          {"finished_at", TimeOrNull(j.finished_at_s)},
          {"version", j.version == 0 ? json(nullptr) : json(j.version)},
          {"accepted", accepted},
          {"reason", j.reason}};
}

json VersionJson(const db::ModelVersionRecord& v, int active_version) {
  return {{"version", v.version},
          {"created_at", FormatTime(v.created_at_s)},
          {"origin", v.origin},
          {"description", v.description},
          {"window_from", TimeOrNull(v.window_from_s)},
          {"window_to", TimeOrNull(v.window_to_s)},
          {"accepted", v.accepted},
          {"reason", v.reason},
          {"fit_job", v.fit_job == 0 ? json(nullptr) : json(v.fit_job)},
          {"active", v.version == active_version}};
}

// A positive integer path segment; false with *response 404 otherwise.
bool PathNumber(const PathParams& params, const std::string& name, int64_t* out,
                Response* response) {
  const std::string& text = params.at(name);
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || value <= 0 || value > (1LL << 40)) {
    *response = ErrorResponse({404, "not_found", "no " + name + " '" + text + "'", ""});
    return false;
  }
  *out = value;
  return true;
}

// The body's time field, or fallback when absent; false with *response 422 when malformed.
bool BodyTime(const json& body, const std::string& name, int64_t fallback, int64_t* out,
              Response* response) {
  if (!body.contains(name)) {
    *out = fallback;
    return true;
  }
  const json& v = body[name];
  std::optional<int64_t> t = v.is_string() ? ParseTime(v.get<std::string>()) : std::nullopt;
  if (!t) {
    *response = ErrorResponse(
        {422, "bad_time", name + " must be an ISO-8601 time with Z or an offset", "/" + name});
    return false;
  }
  *out = *t;
  return true;
}

}  // namespace

Response PostModelFit(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  json body = json::object();
  if (!request.body.empty()) {
    StatusOr<json> parsed = service::ParseJsonBody(request.body);
    if (!parsed.ok()) return StatusResponse(parsed.status());
    body = *parsed;
  }
  if (!body.is_object()) {
    return ErrorResponse(
        {422, "wrong_type", "the body must be an object {from, to, time_budget_s}", ""});
  }
  for (const auto& [key, value] : body.items()) {
    if (key != "from" && key != "to" && key != "time_budget_s") {
      return ErrorResponse({422, "unknown_field", "unknown field '" + key + "'", "/" + key});
    }
  }
  // Default window: the last identify_days up to the newest sample's slot.
  const int64_t newest_to_s = house->snapshot()->last_measurement_s / 900 * 900;
  int64_t to_s = 0, from_s = 0;
  if (!BodyTime(body, "to", newest_to_s, &to_s, &response)) return response;
  const int64_t days_s = static_cast<int64_t>(c.service->options().identify_days) * 86400;
  if (!BodyTime(body, "from", to_s - days_s, &from_s, &response)) return response;
  // This fit's wall-clock budget (default and upper limit: --identify-time-budget-s); the
  // service checks the range.
  double time_budget_s = 0.0;
  if (body.contains("time_budget_s")) {
    const json& b = body["time_budget_s"];
    if (!b.is_number() || !(b.get<double>() > 0.0)) {
      return ErrorResponse(
          {422, "wrong_type", "time_budget_s must be a number of seconds > 0", "/time_budget_s"});
    }
    time_budget_s = b.get<double>();
  }
  auto job = c.service->StartFit(params.at("house"), from_s, to_s, "api", time_budget_s);
  if (!job.ok()) return StatusResponse(job.status());
  Response accepted = JsonResponse(JobJson(c, *job).dump(), 202);
  accepted.headers["Location"] =
      "/api/v1/houses/" + params.at("house") + "/model/fits/" + std::to_string(job->id);
  return accepted;
}

Response ListModelFits(const Context& c, const PathParams& params) {
  auto jobs = c.service->FitJobs(params.at("house"));
  if (!jobs.ok()) return StatusResponse(jobs.status());
  json list = json::array();
  for (const db::FitJobRecord& j : *jobs) list.push_back(JobJson(c, j));
  return JsonResponse(json{{"jobs", list}}.dump());
}

Response GetModelFit(const Context& c, const PathParams& params) {
  Response response;
  int64_t id = 0;
  if (!PathNumber(params, "job", &id, &response)) return response;
  auto job = c.service->FitJob(params.at("house"), id);
  if (!job.ok()) return StatusResponse(job.status());
  return JsonResponse(JobJson(c, *job).dump());
}

Response DeleteModelFit(const Context& c, const PathParams& params) {
  Response response;
  int64_t id = 0;
  if (!PathNumber(params, "job", &id, &response)) return response;
  auto job = c.service->CancelFit(params.at("house"), id);
  if (!job.ok()) return StatusResponse(job.status());
  return JsonResponse(JobJson(c, *job).dump());
}

Response GetModel(const Context& c, const PathParams& params) {
  auto model = c.service->HouseModel(params.at("house"));
  if (!model.ok()) return StatusResponse(model.status());
  return JsonResponse(
      json{{"active_version", model->active_version}, {"mode", model->mode}}.dump());
}

Response ListModelVersions(const Context& c, const PathParams& params) {
  const std::string& id = params.at("house");
  auto model = c.service->HouseModel(id);
  if (!model.ok()) return StatusResponse(model.status());
  auto versions = c.service->ModelVersions(id);
  if (!versions.ok()) return StatusResponse(versions.status());
  json list = json::array();
  for (const db::ModelVersionRecord& v : *versions) {
    list.push_back(VersionJson(v, model->active_version));
  }
  return JsonResponse(json{
      {"active_version", model->active_version},
      {"mode", model->mode},
      {"versions", list}}.dump());
}

Response GetModelVersion(const Context& c, const PathParams& params) {
  Response response;
  int64_t number = 0;
  if (!PathNumber(params, "version", &number, &response)) return response;
  const std::string& id = params.at("house");
  auto model = c.service->HouseModel(id);
  if (!model.ok()) return StatusResponse(model.status());
  auto v = c.service->ModelVersion(id, static_cast<int>(number));
  if (!v.ok()) return StatusResponse(v.status());
  json body = VersionJson(*v, model->active_version);
  body["report"] = json::parse(v->report_json, nullptr, false);
  body["house"] = json::parse(v->house_json, nullptr, false);
  return JsonResponse(body.dump());
}

Response PutModelActive(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = service::ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  if (!body->is_object() || !body->contains("version")) {
    return ErrorResponse({422, "missing", "the body must be {\"version\": N}", "/version"});
  }
  const json& v = (*body)["version"];
  if (!v.is_number_integer() || v.get<int64_t>() < 1 || v.get<int64_t>() > (1 << 30)) {
    return ErrorResponse(
        {422, "wrong_type", "version must be a positive integer (a stored version)", "/version"});
  }
  std::vector<std::string> notes;
  if (Status s = c.service->ActivateModelVersion(params.at("house"), v.get<int>(), &notes);
      !s.ok()) {
    return StatusResponse(s);
  }
  auto model = c.service->HouseModel(params.at("house"));
  if (!model.ok()) return StatusResponse(model.status());
  return JsonResponse(json{
      {"active_version", model->active_version},
      {"mode", model->mode},
      {"notes", notes}}.dump());
}

Response GetMode(const Context& c, const PathParams& params) {
  auto model = c.service->HouseModel(params.at("house"));
  if (!model.ok()) return StatusResponse(model.status());
  return JsonResponse(json{{"mode", model->mode}}.dump());
}

Response PutMode(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = service::ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  if (!body->is_object() || !body->contains("mode")) {
    return ErrorResponse(
        {422, "missing", "the body must be {\"mode\": \"shadow\" | \"active\"}", "/mode"});
  }
  if (!(*body)["mode"].is_string()) {
    return ErrorResponse({422, "wrong_type", "mode must be \"shadow\" or \"active\"", "/mode"});
  }
  if (Status s = c.service->SetMode(params.at("house"), (*body)["mode"].get<std::string>());
      !s.ok()) {
    return StatusResponse(s);
  }
  return GetMode(c, params);
}

// The excitation day (docs/identification.md): the request and the schedule's progress.
Response ExcitationJson(const Context& c, const std::string& id) {
  auto day = c.service->ExcitationDay(id);
  if (!day.ok()) return StatusResponse(day.status());
  const bool requested = day->requested_start_s.has_value();
  auto time_or_null = [&](int64_t t) { return requested ? json(FormatTime(t)) : json(nullptr); };
  json body = {
      {"start", requested ? json(FormatTime(*day->requested_start_s)) : json(nullptr)},
      {"day_start", time_or_null(day->start_s)},
      {"day_end", time_or_null(day->end_s)},
      {"state", day->state},
      {"acting", day->state == "acting"},
      {"progress", requested
                       ? json{{"slots_done", day->slots_done},
                              {"slots", day->slots},
                              {"slot_s", day->slot_s},
                              {"fraction", day->slots > 0 ? static_cast<double>(day->slots_done) /
                                                                static_cast<double>(day->slots)
                                                          : 0.0}}
                       : json(nullptr)},
      {"opening_order", day->opening_order},
      {"scheduled_open", day->scheduled_open}};
  return JsonResponse(body.dump());
}

Response GetExcitation(const Context& c, const PathParams& params) {
  return ExcitationJson(c, params.at("house"));
}

Response PostExcitation(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = service::ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  if (!body->is_object() || !body->contains("start")) {
    return ErrorResponse({422, "missing", "the body must be {\"start\": time}", "/start"});
  }
  int64_t start_s = 0;
  if (!BodyTime(*body, "start", 0, &start_s, &response)) return response;
  if (Status s = c.service->RequestExcitationDay(params.at("house"), start_s); !s.ok()) {
    return StatusResponse(s);
  }
  return ExcitationJson(c, params.at("house"));
}

Response DeleteExcitation(const Context& c, const PathParams& params) {
  if (Status s = c.service->CancelExcitationDay(params.at("house")); !s.ok()) {
    return StatusResponse(s);
  }
  return ExcitationJson(c, params.at("house"));
}

}  // namespace heatmpc::api::handlers
