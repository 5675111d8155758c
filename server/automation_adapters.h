#pragma once
// `heatmpc serve`'s home-automation adapters, started and stopped together: the MQTT
// bridge (server/automation/mqtt_bridge.h) when --mqtt-host is given, and the forecast fetchers
// (server/automation/fetchers/forecast_fetcher.h), which fetch only for houses whose forecast
// sources are enabled. Their command-line options live here so serve.cc only wires them in.
//
// Thread-safety: Start and Stop from the thread that runs serve.

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>

#include "server/automation/fetchers/forecast_fetcher.h"
#include "server/automation/mqtt_bridge.h"
#include "service/automation.h"
#include "service/service.h"

namespace heatmpc::cli {

struct AutomationCliOptions {
  MqttOptions mqtt;
  std::string mqtt_password_file;  // first line is the password; or $HEATMPC_MQTT_PASSWORD
  FetcherOptions fetch;
};

// Adds --mqtt-* and --fetch-* options to serve.
void AddAutomationOptions(CLI::App* serve, AutomationCliOptions* options);

class AutomationAdapters {
 public:
  using Log = std::function<void(int level, const std::string& message)>;  // 0 info 1 warn 2 err
  ~AutomationAdapters() { Stop(); }
  // Returns an error message ("" on success) for options that cannot work (an unreadable
  // password file, TLS files libmosquitto refuses).
  std::string Start(service::Service* service, service::Automation* automation,
                    const AutomationCliOptions& options, size_t max_body_bytes,
                    const std::string& version, Log log);
  void Stop();

 private:
  std::unique_ptr<MqttBridge> bridge_;
  std::unique_ptr<ForecastFetcher> fetcher_;
};

}  // namespace heatmpc::cli
