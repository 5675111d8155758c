#include "service/automation.h"

#include "core/common/time.h"
#include "core/io/house_file.h"
#include "db/store.h"

namespace heatmpc::service {

using nlohmann::json;

StatusOr<std::optional<std::string>> Automation::LoadStoredSettings(
    const std::string& house_id) const {
  return store_->houses().ForecastSourceSettings(house_id);
}

Status Automation::SaveStoredSettings(const std::string& house_id,
                                      const ForecastSourcesConfig& config, int64_t now_s) {
  return store_->houses().SaveForecastSourceSettings(house_id, ForecastSourcesToJson(config),
                                                     now_s);
}

void Automation::LoadLocked(const std::string& house_id) const {
  if (loaded_[house_id] || store_ == nullptr) return;
  auto stored = LoadStoredSettings(house_id);
  if (!stored.ok()) return;  // tried again at the next call
  loaded_[house_id] = true;
  if (!stored->has_value()) return;
  ForecastSourcesConfig config;
  // Stored only after validation; a row that no longer parses is ignored (house file wins).
  if (ParseForecastSourcesJson(**stored, &config).empty()) overrides_[house_id] = config;
}

ForecastSourcesConfig Automation::Effective(const HouseConfig& house) const {
  MutexLock lock(mutex_);
  LoadLocked(house.id);
  auto it = overrides_.find(house.id);
  return it == overrides_.end() ? house.forecast_sources : it->second;
}

std::string Automation::Origin(const std::string& house_id) const {
  MutexLock lock(mutex_);
  LoadLocked(house_id);
  return overrides_.count(house_id) ? "api" : "house_file";
}

Status Automation::Put(const std::string& house_id, const ForecastSourcesConfig& config,
                       int64_t now_s) {
  if (store_ != nullptr) {
    if (Status s = SaveStoredSettings(house_id, config, now_s); !s.ok()) {
      return Internal("storing forecast-source settings: " + s.message())
          .WithReason("storage_error");
    }
  }
  MutexLock lock(mutex_);
  overrides_[house_id] = config;
  loaded_[house_id] = true;
  // New settings are fetched with at once, not at the old schedule's next time.
  for (auto& [key, report] : fetches_) {
    if (key.first == house_id) report.next_attempt_s = 0;
  }
  return Status::Ok();
}

void Automation::ReportFetch(const std::string& house_id, const std::string& kind,
                             const FetchReport& report) {
  MutexLock lock(mutex_);
  fetches_[{house_id, kind}] = report;
}

std::optional<FetchReport> Automation::Fetch(const std::string& house_id,
                                             const std::string& kind) const {
  MutexLock lock(mutex_);
  auto it = fetches_.find({house_id, kind});
  if (it == fetches_.end()) return std::nullopt;
  return it->second;
}

void Automation::ReportMqtt(const MqttReport& report) {
  MutexLock lock(mutex_);
  mqtt_ = report;
}

MqttReport Automation::Mqtt() const {
  MutexLock lock(mutex_);
  return mqtt_;
}

namespace {
json TimeOrNull(int64_t time_s) { return time_s > 0 ? json(FormatTime(time_s)) : json(nullptr); }
}  // namespace

json FetchReportJson(const FetchReport& r) {
  return {{"last_attempt", TimeOrNull(r.last_attempt_s)},
          {"last_success", TimeOrNull(r.last_success_s)},
          {"next_attempt", TimeOrNull(r.next_attempt_s)},
          {"ok", r.last_attempt_s > 0 && r.last_error.empty()},
          {"last_error", r.last_error.empty() ? json(nullptr) : json(r.last_error)},
          {"consecutive_failures", r.consecutive_failures},
          {"successes_total", r.successes_total},
          {"failures_total", r.failures_total},
          {"points_stored", r.points_stored},
          {"first_point", TimeOrNull(r.first_point_s)},
          {"last_point", TimeOrNull(r.last_point_s)},
          {"resolution_s", r.resolution_s},
          {"url", r.url}};
}

json Automation::HealthJson() const {
  MutexLock lock(mutex_);
  json failing = json::array();
  for (const auto& [key, report] : fetches_) {
    if (!report.last_error.empty()) failing.push_back(key.first + "/" + key.second);
  }
  return {
      {"mqtt",
       {{"enabled", mqtt_.enabled},
        {"connected", mqtt_.connected},
        {"last_error", mqtt_.last_error.empty() ? json(nullptr) : json(mqtt_.last_error)}}},
      {"forecast_fetch",
       {{"sources", fetches_.size()}, {"failing", failing.size()}, {"failing_sources", failing}}}};
}

std::string Automation::MetricsText() const {
  MutexLock lock(mutex_);
  std::string t;
  auto line = [&t](const std::string& name, const std::string& labels, double value) {
    t += name + labels + " " + std::to_string(value) + "\n";
  };
  if (mqtt_.enabled) {
    t += "# HELP heatmpc_mqtt_connected 1 while the MQTT bridge is connected to its broker.\n";
    t += "# TYPE heatmpc_mqtt_connected gauge\n";
    line("heatmpc_mqtt_connected", "", mqtt_.connected ? 1 : 0);
    const std::pair<const char*, int64_t> counters[] = {
        {"heatmpc_mqtt_connects_total", mqtt_.connects_total},
        {"heatmpc_mqtt_disconnects_total", mqtt_.disconnects_total},
        {"heatmpc_mqtt_messages_received_total", mqtt_.messages_received_total},
        {"heatmpc_mqtt_commands_accepted_total", mqtt_.commands_accepted_total},
        {"heatmpc_mqtt_commands_rejected_total", mqtt_.commands_rejected_total},
        {"heatmpc_mqtt_publishes_total", mqtt_.publishes_total}};
    for (const auto& [name, value] : counters) {
      t += std::string("# TYPE ") + name + " counter\n";
      line(name, "", static_cast<double>(value));
    }
  }
  if (!fetches_.empty()) {
    t += "# HELP heatmpc_forecast_fetch_total Forecast fetches by house, kind and outcome.\n";
    t += "# TYPE heatmpc_forecast_fetch_total counter\n";
    for (const auto& [key, r] : fetches_) {
      const std::string labels = "{house=\"" + key.first + "\",kind=\"" + key.second + "\"";
      line("heatmpc_forecast_fetch_total", labels + ",outcome=\"success\"}",
           static_cast<double>(r.successes_total));
      line("heatmpc_forecast_fetch_total", labels + ",outcome=\"failure\"}",
           static_cast<double>(r.failures_total));
    }
    t += "# HELP heatmpc_forecast_fetch_failing 1 while the last fetch of the source failed.\n";
    t += "# TYPE heatmpc_forecast_fetch_failing gauge\n";
    for (const auto& [key, r] : fetches_) {
      line("heatmpc_forecast_fetch_failing",
           "{house=\"" + key.first + "\",kind=\"" + key.second + "\"}",
           r.last_error.empty() ? 0 : 1);
    }
    t += "# HELP heatmpc_forecast_fetch_last_success_timestamp_seconds Wall clock of the last "
         "successful fetch.\n";
    t += "# TYPE heatmpc_forecast_fetch_last_success_timestamp_seconds gauge\n";
    for (const auto& [key, r] : fetches_) {
      line("heatmpc_forecast_fetch_last_success_timestamp_seconds",
           "{house=\"" + key.first + "\",kind=\"" + key.second + "\"}",
           static_cast<double>(r.last_success_s));
    }
  }
  return t;
}

}  // namespace heatmpc::service
