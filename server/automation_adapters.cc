#include "server/automation_adapters.h"

#include <unistd.h>

#include <cstdlib>
#include <ctime>
#include <fstream>

#include "server/cli.h"

namespace heatmpc::cli {

void AddAutomationOptions(CLI::App* c, AutomationCliOptions* o) {
  MqttOptions& m = o->mqtt;
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) == 0 && host[0] != '\0') {
    m.client_id = std::string("heatmpc-") + host;
  }
  const char* group = "MQTT (docs/home-automation.md)";
  c->add_option("--mqtt-host", m.host, "MQTT broker host; enables the MQTT bridge")->group(group);
  c->add_option("--mqtt-port", m.port, "MQTT broker port (8883 is usual with TLS)")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str()
      ->group(group);
  c->add_option("--mqtt-client-id", m.client_id,
                "client id; keep it fixed: the broker keeps the session under it")
      ->capture_default_str()
      ->group(group);
  c->add_option("--mqtt-username", m.username, "user name at the broker")->group(group);
  c->add_option("--mqtt-password-file", o->mqtt_password_file,
                "file whose first line is the broker password (or set HEATMPC_MQTT_PASSWORD)")
      ->check(ReadableFile("MQTT password file"))
      ->group(group);
  c->add_option("--mqtt-tls-ca-file", m.tls_ca_file, "enables TLS: the CA that signed the broker")
      ->check(ReadableFile("MQTT CA file"))
      ->group(group);
  c->add_option("--mqtt-tls-cert", m.tls_cert_file, "client certificate (with --mqtt-tls-key)")
      ->check(ReadableFile("MQTT client certificate"))
      ->group(group);
  c->add_option("--mqtt-tls-key", m.tls_key_file, "client key")
      ->check(ReadableFile("MQTT client key"))
      ->group(group);
  c->add_flag("--mqtt-tls-insecure", m.tls_insecure,
              "do not check the broker's host name against its certificate (tests only)")
      ->group(group);
  c->add_option("--mqtt-prefix", m.topic_prefix, "first level of heatmpc's topics")
      ->capture_default_str()
      ->group(group);
  c->add_option("--mqtt-discovery-prefix", m.discovery_prefix,
                "Home Assistant discovery prefix; empty turns discovery off")
      ->capture_default_str()
      ->group(group);
  c->add_option("--mqtt-keepalive-s", m.keepalive_s, "MQTT keep-alive, s")
      ->check(CLI::Range(5, 3600))
      ->capture_default_str()
      ->group(group);
  c->add_option("--mqtt-reconnect-max-s", m.reconnect_max_s,
                "longest wait between reconnect attempts (from 1 s, doubling), s")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str()
      ->group(group);
  const char* fetch = "Forecast fetchers (docs/home-automation.md)";
  c->add_option("--energi-data-service-url", o->fetch.energi_data_service_url,
                "base URL of Energi Data Service (day-ahead prices)")
      ->capture_default_str()
      ->group(fetch);
  c->add_option("--open-meteo-url", o->fetch.open_meteo_url, "base URL of Open-Meteo (weather)")
      ->capture_default_str()
      ->group(fetch);
  c->add_option("--fetch-retry-s", o->fetch.retry_min_s,
                "first retry after a failed fetch; doubles up to the refresh interval, s")
      ->check(CLI::Range(1, 86400))
      ->capture_default_str()
      ->group(fetch);
}

std::string AutomationAdapters::Start(service::Service* service, service::Automation* automation,
                                      const AutomationCliOptions& options, size_t max_body_bytes,
                                      const std::string& version, Log log) {
  FetcherOptions fetch = options.fetch;
  if (!fetch.now_s) fetch.now_s = [] { return static_cast<int64_t>(std::time(nullptr)); };
  fetcher_ = std::make_unique<ForecastFetcher>(service, automation, fetch, log);
  fetcher_->Start();
  if (options.mqtt.host.empty()) return "";
  MqttOptions mqtt = options.mqtt;
  mqtt.version = version;
  mqtt.limits.max_payload_bytes = max_body_bytes;
  if (!options.mqtt_password_file.empty()) {
    std::ifstream in(options.mqtt_password_file);
    if (!in || !std::getline(in, mqtt.password)) {
      return "cannot read the MQTT password from " + options.mqtt_password_file;
    }
  } else if (const char* env = std::getenv("HEATMPC_MQTT_PASSWORD")) {
    mqtt.password = env;
  }
  if (FieldProblems invalid = mqtt.Validate(); !invalid.empty()) return JoinProblems(invalid);
  bridge_ = std::make_unique<MqttBridge>(service, automation, mqtt, log);
  if (Status s = bridge_->Start(); !s.ok()) return s.message();
  return "";
}

void AutomationAdapters::Stop() {
  if (bridge_) bridge_->Stop();
  if (fetcher_) fetcher_->Stop();
}

}  // namespace heatmpc::cli
