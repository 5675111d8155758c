#pragma once
// What the server's home-automation adapters (the MQTT bridge and the forecast fetchers in
// server/automation/) share with the REST API: each house's forecast-source settings as the API
// sets them (persisted; they override the house file's "forecast_sources" section), the fetchers'
// outcome per house and source, and the MQTT bridge's connection report. The API serves these
// (GET/PUT .../forecast-sources, health, metrics); the adapters read the settings and write their
// reports. docs/home-automation.md.
//
// Thread-safety: every method may be called from any thread (one short mutex).

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

#include "core/common/status.h"
#include "core/house/house.h"
#include "service/thread_annotations.h"

namespace heatmpc::db {
class Store;  // db/store.h
}  // namespace heatmpc::db

namespace heatmpc::service {

// The outcome of one house's fetcher of one kind ("prices" or "weather").
struct FetchReport {
  int64_t last_attempt_s = 0;  // wall clock; 0 = never tried
  int64_t last_success_s = 0;  // 0 = never succeeded
  int64_t next_attempt_s = 0;
  std::string last_error;  // of the last attempt; empty when it succeeded
  int consecutive_failures = 0;
  int64_t successes_total = 0;
  int64_t failures_total = 0;
  size_t points_stored = 0;   // by the last success
  int64_t first_point_s = 0;  // of the last success
  int64_t last_point_s = 0;
  int64_t resolution_s = 0;  // spacing of the last success's points (900 for quarter hours)
  std::string url;           // of the last attempt, without credentials
};

// The MQTT bridge as it last reported itself.
struct MqttReport {
  bool enabled = false;
  bool connected = false;
  std::string broker;  // host:port
  int64_t connects_total = 0;
  int64_t disconnects_total = 0;
  int64_t messages_received_total = 0;
  int64_t commands_accepted_total = 0;
  int64_t commands_rejected_total = 0;
  int64_t publishes_total = 0;
  int64_t last_connect_s = 0;  // wall clock
  std::string last_error;
};

class Automation {
 public:
  // store may be null (no persistence: tests).
  explicit Automation(db::Store* store) : store_(store) {}

  // The settings in force: the API's when set (read from the store at the first call for
  // the house), else the house file's.
  ForecastSourcesConfig Effective(const HouseConfig& house) const;
  // "api" or "house_file".
  std::string Origin(const std::string& house_id) const;
  // Validated settings (ValidateForecastSources) from PUT: stored first, then in force; the
  // house's fetchers are due at once.
  Status Put(const std::string& house_id, const ForecastSourcesConfig& config, int64_t now_s);

  void ReportFetch(const std::string& house_id, const std::string& kind, const FetchReport& report);
  std::optional<FetchReport> Fetch(const std::string& house_id, const std::string& kind) const;
  void ReportMqtt(const MqttReport& report);
  MqttReport Mqtt() const;

  // {"mqtt": {...}, "forecast_fetch": {"sources": n, "failing": m, "failing_sources": [...]}}
  nlohmann::json HealthJson() const;
  // Prometheus text: MQTT connection and counters, fetch outcomes per house and kind.
  std::string MetricsText() const;

 private:
  // Reads the settings PUT stored for the house, once.
  void LoadLocked(const std::string& house_id) const REQUIRES(mutex_);

  // The only two calls into the store (kept together so a change of the store's interface
  // touches these two functions only): the stored settings JSON of the house (nullopt when
  // none was PUT) and saving them.
  StatusOr<std::optional<std::string>> LoadStoredSettings(const std::string& house_id) const;
  Status SaveStoredSettings(const std::string& house_id, const ForecastSourcesConfig& config,
                            int64_t now_s);

  db::Store* const store_;
  mutable Mutex mutex_;
  mutable std::map<std::string, ForecastSourcesConfig> overrides_ GUARDED_BY(mutex_);
  mutable std::map<std::string, bool> loaded_ GUARDED_BY(mutex_);
  std::map<std::pair<std::string, std::string>, FetchReport> fetches_ GUARDED_BY(mutex_);
  MqttReport mqtt_ GUARDED_BY(mutex_);
};

// The fetch report as served (times ISO-8601 UTC, null when never).
nlohmann::json FetchReportJson(const FetchReport& report);

}  // namespace heatmpc::service
