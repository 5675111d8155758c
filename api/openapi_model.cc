// OpenAPI paths of model versions, fit jobs and the house's mode (docs/identification.md).
#include "api/openapi.h"

namespace heatmpc::api {
namespace {

using nlohmann::json;

json Error(const std::string& description) {
  return {
      {"description", description},
      {"content", {{"application/json", {{"schema", {{"$ref", "#/components/schemas/Error"}}}}}}}};
}
json Typed(const char* type, const std::string& description, bool nullable = false) {
  json j = {{"type", type}, {"description", description}};
  if (nullable) j["nullable"] = true;
  return j;
}
json Time(const std::string& description, bool nullable = false) {
  json j = Typed("string", description + " (ISO-8601 UTC)", nullable);
  j["format"] = "date-time";
  return j;
}
json Obj(json properties) { return {{"type", "object"}, {"properties", std::move(properties)}}; }
json Ok(const std::string& description, json schema) {
  return {{"description", description},
          {"content", {{"application/json", {{"schema", std::move(schema)}}}}}};
}
json Param(const std::string& name, const std::string& description) {
  return {{"name", name},
          {"in", "path"},
          {"required", true},
          {"schema", {{"type", "string"}}},
          {"description", description}};
}
json Body(json schema) {
  return {{"required", true}, {"content", {{"application/json", {{"schema", std::move(schema)}}}}}};
}
// A body whose fields are all optional: none at all (Content-Length 0, no Content-Type)
// is the empty object.
json OptionalBody(json schema) {
  json body = Body(std::move(schema));
  body["required"] = false;
  body["description"] = "optional: no body is {}";
  return body;
}
// The errors every route here may answer, plus its own.
json Responses(json own, bool write, bool body) {
  own["404"] = Error("unknown house, version or job");
  own["405"] = Error("method not allowed on this path");
  own["500"] = Error("internal or storage error");
  own["401"] = Error(write ? "missing or wrong bearer token"
                           : "missing or wrong bearer token (only with a read token)");
  if (body) {
    own["400"] = Error("malformed JSON");
    own["413"] = Error("body larger than the configured limit");
    own["415"] = Error("Content-Type is not application/json");
  }
  return own;
}
json Op(const std::string& summary, json responses, json parameters, json body = nullptr,
        bool write = false) {
  json op = {{"summary", summary}, {"responses", std::move(responses)}, {"parameters", parameters}};
  if (!body.is_null()) op["requestBody"] = std::move(body);
  if (write) op["security"] = json::array({{{"bearer", json::array()}}});
  return op;
}

json JobSchema() {
  return Obj({{"id", Typed("integer", "job id")},
              {"house", Typed("string", "house id")},
              {"state",
               {{"type", "string"},
                {"enum", json::array({"queued", "running", "done", "failed", "cancelled"})},
                {"description",
                 "done: a version was stored (accepted or rejected, see accepted; a fit that "
                 "reached its time budget is stored rejected with that reason); failed: "
                 "reason says why, nothing changed (also a job interrupted by a restart); "
                 "cancelled: by DELETE, before or while it ran, nothing stored"}}},
              {"requested_by", Typed("string", "api or nightly")},
              {"from", Time("window start")},
              {"to", Time("window end (exclusive)")},
              {"created_at", Time("wall clock", true)},
              {"started_at", Time("wall clock", true)},
              {"finished_at", Time("wall clock", true)},
              {"version", Typed("integer", "the model version the fit stored", true)},
              {"accepted", Typed("boolean", "the stored version passed validation", true)},
              {"reason", Typed("string", "the verdict with its reason, or why the job failed")}});
}

json VersionSchema() {
  return Obj({{"version", Typed("integer", "1, 2, ... per house")},
              {"created_at", Time("wall clock")},
              {"origin",
               {{"type", "string"},
                {"enum", json::array({"house_file", "fit", "manual"})},
                {"description", "a house file (created, PUT) or a fit"}}},
              {"description", Typed("string", "where it came from")},
              {"window_from", Time("a fit's data window", true)},
              {"window_to", Time("a fit's data window (exclusive)", true)},
              {"accepted", Typed("boolean", "a fit passed validation (house files: true)")},
              {"reason", Typed("string", "why accepted or rejected")},
              {"fit_job", Typed("integer", "the job that made it", true)},
              {"active", Typed("boolean", "the version the filters and both MPCs use")}});
}

}  // namespace

void AddModelOpenApi(json* paths) {
  json& p = *paths;
  const std::string h = "/api/v1/houses/{house}";
  const json hp = json::array({Param("house", "house id, e.g. default")});
  json jp = hp;
  jp.push_back(Param("job", "fit job id"));
  json vp = hp;
  vp.push_back(Param("version", "model version number"));
  const json model = Obj({{"active_version", Typed("integer", "the version in use")},
                          {"mode", Typed("string", "shadow or active")}});
  p[h + "/model"]["get"] = Op("the active model version and the mode",
                              Responses({{"200", Ok("model", model)}}, false, false), hp);
  p[h + "/model/fits"]["post"] = Op(
      "start a fit of the stored samples in [from, to) (default: the last identify_days up to the "
      "newest sample); the window and its data are checked first (422 naming /from or /to: too "
      "short, in the future, a gap, a room never measured, constant or unheated data). 202 with "
      "the job; poll GET .../model/fits/{job}. One fit runs at a time, process-wide. A fit that "
      "reaches its wall-clock budget (time_budget_s, default and upper limit the server's "
      "--identify-time-budget-s, 900 s) stops, is validated and stored as rejected with the "
      "reason \"rejected: time budget of N s reached after K iterations; ...\"",
      Responses({{"202", Ok("queued", JobSchema())},
                 {"409", Error("the house has a fit queued or running (code fit_in_progress)")},
                 {"422", Error("bad window or data not rich enough (field /from or /to), or a "
                               "bad time_budget_s (field /time_budget_s)")}},
                true, true),
      hp,
      OptionalBody(Obj({{"from", Time("window start; default to - identify_days")},
                        {"to", Time("window end; default the newest sample's slot")},
                        {"time_budget_s",
                         {{"type", "number"},
                          {"exclusiveMinimum", 0},
                          {"description",
                           "this fit's wall-clock budget, s: > 0 and at most the server's "
                           "--identify-time-budget-s (its default)"}}}})),
      true);
  p[h + "/model/fits"]["get"] = Op(
      "the house's fit jobs, newest first (at most 100)",
      Responses({{"200", Ok("jobs", Obj({{"jobs", {{"type", "array"}, {"items", JobSchema()}}}}))}},
                false, false),
      hp);
  p[h + "/model/fits/{job}"]["get"] =
      Op("one fit job", Responses({{"200", Ok("job", JobSchema())}}, false, false), jp);
  p[h + "/model/fits/{job}"]["delete"] =
      Op("cancel a fit job: a queued job at once; a running fit is stopped (the fit checks "
         "for it every few simulations) and the answer comes when it has ended, state "
         "cancelled, no version stored, the active version and mode unchanged",
         Responses({{"200", Ok("the job", JobSchema())},
                    {"409", Error("the job already ended (code job_finished)")}},
                   true, false),
         jp, nullptr, true);
  json list = VersionSchema();
  p[h + "/model/versions"]["get"] =
      Op("every model version of the house (house files and fits, accepted or rejected), oldest "
         "first",
         Responses(
             {{"200", Ok("versions", Obj({{"active_version", Typed("integer", "in use")},
                                          {"mode", Typed("string", "shadow or active")},
                                          {"versions", {{"type", "array"}, {"items", list}}}}))}},
             false, false),
         hp);
  json detail = VersionSchema();
  const json celsius = {{"type", "array"},
                        {"items", {{"type", "number"}, {"nullable", true}}},
                        {"description", "one per holdout sample, degrees C to 0.01 K"}};
  json report = Typed(
      "object",
      "the validation report of a fit (as heatmpc identify --json writes it: per room old/new "
      "RMS at 1, 6, 24 h on the held-out days, parameters old/new/std_error, held_parameters "
      "(the ones the data could not determine, with why), fit summary with budget_reached, "
      "holdout_series, and single_zone, below); {} for a house file");
  report["properties"] = {
      {"holdout_series",
       Obj({{"start", Time("the first held-out sample")},
            {"step_s", Typed("number", "seconds between samples (900)")},
            {"origin_every_s",
             Typed("number",
                   "each prediction runs open loop from the validation filter's estimate at "
                   "start + n * origin_every_s (the longest horizon, 24 h) to the next origin")},
            {"rooms",
             {{"type", "array"},
              {"items", Obj({{"room", Typed("string", "room id")},
                             {"measured_c", celsius},
                             {"old_c", celsius},
                             {"new_c", celsius}})},
              {"description",
               "per room: measured (null where missing) against the prior model's (old_c) and "
               "the fitted model's (new_c) prediction; absent from reports made before"}}}})}};
  detail["properties"]["report"] = report;
  // The single-zone fit's block of the report (thesis section 4.2, docs/identification.md).
  const json rms = Typed("object",
                         "RMS of the mean room temperature by horizon (\"1h\", "
                         "\"6h\", \"24h\"), K; null where not measured");
  detail["properties"]["report"]["properties"]["single_zone"] = Obj(
      {{"fitted", Typed("boolean",
                        "false: not fitted (fit_single_zone off, or too few samples "
                        "with a mean room temperature; reason says which)")},
       {"accepted", Typed("boolean",
                          "its own verdict: no worse and better by the multi-zone margin at the "
                          "last horizon; the version carries the fitted single_zone section "
                          "only when this and the version's accepted are both true")},
       {"reason", Typed("string", "why fitted, accepted or rejected")},
       {"fit_samples", Typed("integer", "fit-window samples with a mean room temperature")},
       {"measured_heat_samples",
        Typed("integer",
              "samples whose heat P_h was measured (else the model's heat into the "
              "floors)")},
       {"old_rms_k", rms},
       {"new_rms_k", rms},
       {"predictions", Typed("integer", "holdout predictions compared at the last horizon")},
       {"parameters",
        {{"type", "array"},
         {"items", Obj({{"path", Typed("string", "house-file pointer, /single_zone/...")},
                        {"old", Typed("number", "prior value")},
                        {"new", Typed("number", "fitted value")},
                        {"std_error", Typed("number", "from J^T J; null when singular", true)}})}}},
       {"fit", Typed("object",
                     "iterations, simulations, fit_rms_old_k, fit_rms_new_k, wall_s, "
                     "converged")}});
  detail["properties"]["house"] = Typed("object", "the version's house file");
  p[h + "/model/versions/{version}"]["get"] =
      Op("one model version with its validation report and house file",
         Responses({{"200", Ok("version", detail)}}, false, false), vp);
  p[h + "/model/active"]["put"] =
      Op("choose the active model version (adopt a fit, or roll back to an older version): the "
         "house is reopened with it and the estimators carry on from their state, so the setpoints "
         "do not jump; recorded as an event model_activated",
         Responses(
             {{"200", Ok("the model now",
                         Obj({{"active_version", Typed("integer", "in use")},
                              {"mode", Typed("string", "shadow or active")},
                              {"notes", {{"type", "array"}, {"items", {{"type", "string"}}}}}}))},
              {"422", Error("no such version, or version not a positive integer (/version)")}},
             true, true),
         hp, Body(Obj({{"version", Typed("integer", "a stored version")}})), true);
  const json mode = Obj({{"mode",
                          {{"type", "string"},
                           {"enum", json::array({"shadow", "active"})},
                           {"description",
                            "shadow: setpoints are computed and marked advisory, the "
                            "house keeps its own thermostats; active: the house follows "
                            "them"}}}});
  const json excitation = Obj(
      {{"start", Time("start of the requested excitation day; null: none requested", true)},
       {"day_start", Time("the day runs from the slot of start ...", true)},
       {"day_end", Time("... for 24 h", true)},
       {"state",
        {{"type", "string"},
         {"enum", json::array({"none", "scheduled", "acting", "finished"})},
         {"description",
          "scheduled: not begun; acting: the last slot stepped lies inside the day, whose "
          "setpoints are marked excitation: true; finished: the day is over"}}},
       {"acting", Typed("boolean", "state is acting")},
       {"progress",
        {{"type", "object"},
         {"nullable", true},
         {"properties",
          {{"slots_done", Typed("integer", "slots of the day stepped, the one in force counted")},
           {"slots", Typed("integer", "slots in the day (96 of 15 min)")},
           {"slot_s", Typed("integer", "length of a slot, s")},
           {"fraction", Typed("number", "slots_done / slots")}}}}},
       {"opening_order",
        {{"type", "array"},
         {"items", {{"type", "string"}}},
         {"description",
          "the randomised order the rooms open (and, half a period later, close) in, each "
          "period of 6 h (thesis Table 2.1)"}}},
       {"scheduled_open",
        {{"type", "array"},
         {"items", {{"type", "string"}}},
         {"description",
          "rooms the schedule has open in the slot in force (acting only); the comfort guard "
          "may differ, the setpoints say what is commanded"}}}});
  p[h + "/model/excitation"]["get"] =
      Op("the requested excitation day and how far it has got",
         Responses({{"200", Ok("request", excitation)}}, false, false), hp);
  p[h + "/model/excitation"]["post"] =
      Op("request an excitation day: for 24 h from the slot of start the valves follow the "
         "excitation schedule (a rotation after thesis Table 2.1: each room a 6 h square wave "
         "lagging the one before, not the thesis's staircase; docs/identification.md) instead "
         "of the comfort MPC, inside the comfort band (a room near its lower bound is heated, one "
         "near its upper "
         "bound closed), with the heat pump on and the heating curve's supply; frost-safe "
         "heating and the heat pump's switching limits keep priority. Replaces an earlier "
         "request; recorded as an event excitation_requested, then excitation_started and "
         "excitation_ended at the day's edges",
         Responses({{"200", Ok("request", excitation)},
                    {"422", Error("start missing, not a time, more than one slot before the "
                                  "house's clock (start_in_past) or more than 14 days after it "
                                  "(start_too_far) (/start)")}},
                   true, true),
         hp, Body(Obj({{"start", Time("start of the day")}})), true);
  p[h + "/model/excitation"]["delete"] =
      Op("cancel the excitation day: one under way ends at once (event excitation_ended; the "
         "next step is the usual controller's), one not begun is dropped (excitation_cancelled)",
         Responses({{"200", Ok("request (now none)", excitation)},
                    {"404", Error("unknown house, or no excitation day requested "
                                  "(code no_excitation_day)")}},
                   true, false),
         hp, nullptr, true);
  p[h + "/mode"]["get"] =
      Op("the house's mode", Responses({{"200", Ok("mode", mode)}}, false, false), hp);
  p[h + "/mode"]["put"] =
      Op("switch shadow/active; recorded as an event mode_set",
         Responses({{"200", Ok("mode", mode)}, {"422", Error("not shadow or active (/mode)")}},
                   true, true),
         hp, Body(mode), true);
}

}  // namespace heatmpc::api
