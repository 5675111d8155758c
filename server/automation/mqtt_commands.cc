#include "server/automation/mqtt_commands.h"

#include <nlohmann/json.hpp>

#include "api/http_types.h"
#include "core/common/time.h"
#include "service/wire_grid_limits.h"
#include "service/wire_input.h"
#include "service/wire_output.h"

namespace heatmpc::cli {
namespace {

using nlohmann::json;

MqttReply ErrorReply(const MqttTopics& topics, const std::string& house_id,
                     const std::string& topic, const api::ApiError& error) {
  json body = json::parse(api::ErrorResponse(error).body);
  body["topic"] = topic;
  body["http_status"] = error.status;
  // A topic that names no house may be any bytes (a broker need not check UTF-8): they
  // are echoed with U+FFFD, as ErrorResponse does with the message.
  return {topics.House(house_id, "error"),
          body.dump(-1, ' ', false, json::error_handler_t::replace), false};
}

MqttReply StatusReply(const MqttTopics& topics, const std::string& house_id,
                      const std::string& topic, const Status& status) {
  return ErrorReply(topics, house_id, topic, api::ErrorFromStatus(status));
}

MqttReply Measurements(service::Service* service, const MqttTopics& topics,
                       service::HouseRuntime* house, const std::string& topic, const json& body) {
  const std::string& id = house->house().id;
  std::vector<Measurement> samples;
  std::vector<std::string> pointers, ignored;
  const service::ServiceOptions& o = service->options();
  if (Status s = service::ParseMeasurements(
          body, house->house(), o.ranges, o.max_samples_per_request, &samples, &pointers, &ignored);
      !s.ok()) {
    return StatusReply(topics, id, topic, s);
  }
  const size_t accepted = samples.size();
  service::MeasurementsOutcome outcome;
  if (Status s = house->AddMeasurements(std::move(samples), pointers, &outcome); !s.ok()) {
    return StatusReply(topics, id, topic, s);
  }
  // The same answer as REST's (POST .../measurements).
  json result = {
      {"topic", topic}, {"accepted", accepted}, {"control_steps_run", outcome.steps_run}};
  if (!ignored.empty()) result["ignored"] = ignored;
  if (!outcome.warnings.empty()) result["warnings"] = outcome.warnings;
  return {topics.House(id, "result"), result.dump(), true};
}

MqttReply References(const MqttTopics& topics, service::HouseRuntime* house,
                     const std::string& topic, const json& body, bool bare_number) {
  const std::string& id = house->house().id;
  std::vector<std::pair<int, double>> references;
  if (Status s = service::ParseReferences(body, house->house(), &references); !s.ok()) {
    // A bare number is the whole payload: the field to blame is the payload itself.
    if (bare_number) {
      s = Status(s.code(), s.message()).WithReason(s.reason()).WithField("");
    }
    return StatusReply(topics, id, topic, s);
  }
  if (Status s = house->SetReferences(references); !s.ok()) {
    return StatusReply(topics, id, topic, s);
  }
  json result = service::ReferencesJson(*house->snapshot(), house->house());
  result["topic"] = topic;
  return {topics.House(id, "result"), result.dump(), true};
}

MqttReply Forecast(service::Service* service, const MqttTopics& topics,
                   service::HouseRuntime* house, const std::string& topic, const json& body,
                   const std::string& kind_name) {
  const std::string& id = house->house().id;
  service::ForecastKind kind = service::ForecastKind::kWeather;
  for (auto k : {service::ForecastKind::kWeather, service::ForecastKind::kPrices,
                 service::ForecastKind::kPv}) {
    if (kind_name == service::ForecastKindName(k)) kind = k;
  }
  service::ParsedForecast forecast;
  const service::ServiceOptions& o = service->options();
  if (Status s = service::ParseForecast(body, kind, o.ranges, o.max_forecast_points, &forecast);
      !s.ok()) {
    return StatusReply(topics, id, topic, s);
  }
  if (Status s = house->PutForecast(kind, forecast); !s.ok()) {
    return StatusReply(topics, id, topic, s);
  }
  json result = {{"topic", topic},
                 {"accepted", forecast.size()},
                 {"replaced_from", FormatTime(forecast.first_time_s())}};
  return {topics.House(id, "result"), result.dump(), true};
}

// P/H/mode/set: shadow or active, through the service call REST's PUT .../mode makes.
// Home Assistant's select entity sends the option as it is ("active"), so the payload may be
// the bare word, a JSON string or REST's body {"mode": "active"}.
MqttReply Mode(service::Service* service, const MqttTopics& topics, const std::string& house_id,
               const std::string& topic, const std::string& payload) {
  std::string mode = payload;
  bool bare = true;  // the payload itself is to blame for a bad mode (field null)
  if (!payload.empty() && (payload.front() == '{' || payload.front() == '"')) {
    StatusOr<json> body = service::ParseJsonBody(payload);
    if (!body.ok()) return StatusReply(topics, house_id, topic, body.status());
    if (body->is_string()) {
      mode = body->get<std::string>();
    } else if (body->is_object() && body->contains("mode") && (*body)["mode"].is_string()) {
      mode = (*body)["mode"].get<std::string>();
      bare = false;
    } else {
      return ErrorReply(
          topics, house_id, topic,
          {422, "missing", "the body must be {\"mode\": \"shadow\" | \"active\"}", "/mode"});
    }
  }
  if (Status s = service->SetMode(house_id, mode); !s.ok()) {
    if (bare && s.field() == "/mode") {
      s = Status(s.code(), s.message()).WithReason(s.reason()).WithField("");
    }
    return StatusReply(topics, house_id, topic, s);
  }
  // REST's answer (GET .../mode).
  auto model = service->HouseModel(house_id);
  if (!model.ok()) return StatusReply(topics, house_id, topic, model.status());
  json result = {
      {"topic", topic}, {"active_version", model->active_version}, {"mode", model->mode}};
  return {topics.House(house_id, "result"), result.dump(), true};
}

// P/H/grid_limits/set: the body of PUT .../grid-limits, through the same parser and the same
// store call, so a push over MQTT replaces the earlier ones as a PUT does (an empty list
// clears them). The answer is REST's body (GET .../grid-limits).
MqttReply GridLimits(const MqttTopics& topics, service::HouseRuntime* house,
                     const std::string& topic, const json& body) {
  const std::string& id = house->house().id;
  std::vector<GridLimitInterval> intervals;
  if (Status s = service::ParseGridLimits(body, house->house(), &intervals); !s.ok()) {
    return StatusReply(topics, id, topic, s);
  }
  if (Status s = house->SetGridLimits(intervals); !s.ok()) {
    return StatusReply(topics, id, topic, s);
  }
  json result = service::GridLimitsResourceJson(*house->snapshot(), house->house());
  result["topic"] = topic;
  return {topics.House(id, "result"), result.dump(), true};
}

}  // namespace

bool IsCommandTopic(const MqttTopics& topics, const std::string& topic) {
  const std::string head = topics.prefix + "/";
  if (topic.compare(0, head.size(), head) != 0) return false;
  const std::vector<std::string> l = TopicLevels(topic.substr(head.size()));
  if (l.size() == 2) return l[1] == "measurements";
  if (l.size() == 3) {
    return (l[1] == "references" || l[1] == "mode" || l[1] == "grid_limits") && l[2] == "set";
  }
  if (l.size() == 4) {
    return l[1] == "forecasts" && l[3] == "set" &&
           (l[2] == "weather" || l[2] == "prices" || l[2] == "pv");
  }
  if (l.size() == 5) return l[1] == "rooms" && l[3] == "reference" && l[4] == "set";
  return false;
}

MqttReply HandleCommand(service::Service* service, const MqttTopics& topics,
                        const MqttCommandLimits& limits, const std::string& topic,
                        const std::string& payload) {
  if (!IsCommandTopic(topics, topic)) return {};
  const std::vector<std::string> l = TopicLevels(topic.substr(topics.prefix.size() + 1));
  const std::string& house_id = l[0];
  auto house = service->Find(house_id);
  if (!house) {
    return ErrorReply(topics, house_id, topic,
                      {404, "unknown_house", "no house '" + house_id + "'", ""});
  }
  if (payload.size() > limits.max_payload_bytes) {
    return ErrorReply(topics, house_id, topic,
                      {413, "too_large",
                       "payload of " + std::to_string(payload.size()) + " bytes is larger than " +
                           std::to_string(limits.max_payload_bytes),
                       ""});
  }
  if (l.size() == 3 && l[1] == "mode") return Mode(service, topics, house_id, topic, payload);
  StatusOr<json> body = service::ParseJsonBody(payload);
  if (!body.ok()) return StatusReply(topics, house_id, topic, body.status());
  if (l.size() == 2) return Measurements(service, topics, house.get(), topic, *body);
  if (l.size() == 3 && l[1] == "grid_limits") return GridLimits(topics, house.get(), topic, *body);
  if (l.size() == 3) return References(topics, house.get(), topic, *body, false);
  if (l.size() == 4) return Forecast(service, topics, house.get(), topic, *body, l[2]);
  // P/H/rooms/R/reference/set: a bare number, as Home Assistant's climate entity sends it.
  if (!body->is_number()) {
    return ErrorReply(topics, house_id, topic,
                      {422, "invalid", "the payload must be a number (the reference in C)", ""});
  }
  json references = {{"rooms", {{l[2], *body}}}};
  return References(topics, house.get(), topic, references, true);
}

}  // namespace heatmpc::cli
