#pragma once
// The MQTT bridge of `heatmpc serve --mqtt-host` (docs/home-automation.md): publishes each
// house's outputs on retained topics, takes measurements and references from command
// topics (server/automation/mqtt_commands.h: the same service calls and validation as REST), and
// announces every house to Home Assistant by MQTT discovery (server/automation/home_assistant.h).
//
// Threads: the network thread (mosquitto_loop; it also makes the first connection and every
// reconnection, with backoff) only queues incoming
// commands, so a control step never holds up keep-alive; `workers` threads run the
// commands (a house always on the same worker, so its messages keep their order); one
// publisher thread publishes whatever changed, every publish_poll_ms or as soon as a
// command has run (REST writes show up on MQTT the same way).
//
// Delivery: subscriptions are QoS 1 in a persistent session (clean session off, a fixed
// client id), so commands published while the bridge is away (broker restart, network
// outage) are queued by the broker and delivered when it reconnects; a command delivered
// twice (QoS 1 is at least once) changes nothing the second time, since a sample for the
// same time replaces itself and a reference is a value, not a step. Reconnects back off
// exponentially from reconnect_min_s to reconnect_max_s.
//
// Thread-safety: Start and Stop from one thread; everything else is internal.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "core/common/problems.h"
#include "server/automation/mqtt_commands.h"
#include "server/automation/mqtt_topics.h"
#include "service/automation.h"
#include "service/service.h"

struct mosquitto;
struct mosquitto_message;

namespace heatmpc::cli {

struct MqttOptions {
  std::string host;  // the broker; empty: no MQTT
  int port = 1883;   // 8883 is usual with TLS
  // Must stay the same across restarts: the broker keeps the session (subscriptions and
  // queued commands) under it.
  std::string client_id = "heatmpc";
  std::string username;  // empty: anonymous
  std::string password;
  std::string tls_ca_file;    // non-empty: TLS, verifying the broker against this CA
  std::string tls_cert_file;  // client certificate (with tls_key_file), optional
  std::string tls_key_file;
  bool tls_insecure = false;  // skip the broker host-name check (never in production)
  std::string topic_prefix = "heatmpc";
  std::string discovery_prefix = "homeassistant";  // empty: no Home Assistant discovery
  int keepalive_s = 30;
  int reconnect_min_s = 1;  // first reconnect delay; doubles up to reconnect_max_s
  int reconnect_max_s = 60;
  int publish_poll_ms = 500;   // how often the publisher looks for changes made over REST
  int workers = 2;             // threads running commands
  size_t queue_limit = 10000;  // queued commands per worker before the network loop waits
  MqttCommandLimits limits;
  std::string version = "0";
  // Every problem, each naming its field (the option's name) and the rule; empty: valid.
  FieldProblems Validate() const;
};

class MqttBridge {
 public:
  using Log = std::function<void(int level, const std::string& message)>;  // 0 info 1 warn 2 err
  MqttBridge(service::Service* service, service::Automation* automation, MqttOptions options,
             Log log);
  ~MqttBridge();
  MqttBridge(const MqttBridge&) = delete;
  MqttBridge& operator=(const MqttBridge&) = delete;

  // Starts the threads and the first connection attempt (a broker that is not up yet is
  // retried with backoff). Fails only on options libmosquitto refuses (TLS files).
  Status Start();
  // Publishes "offline", disconnects, runs the commands already received, stops.
  void Stop();

 private:
  struct Command {
    std::string topic;
    std::string payload;
  };
  struct Worker {
    std::mutex mutex;
    std::condition_variable ready;  // a command was queued, or stopping
    std::condition_variable room;   // the queue has room again
    std::deque<Command> queue;      // GUARDED_BY(mutex)
    std::thread thread;
  };

  static void OnConnect(mosquitto* m, void* self, int rc);
  static void OnDisconnect(mosquitto* m, void* self, int rc);
  static void OnMessage(mosquitto* m, void* self, const mosquitto_message* message);
  void Connected(int rc);
  void Disconnected(int rc);
  void Received(const std::string& topic, const std::string& payload, bool retained);
  void RunNetwork();
  void RunWorker(Worker* worker);
  void RunPublisher();
  void PublishHouse(const std::shared_ptr<service::HouseRuntime>& house, bool discovery);
  // Deletes the retained messages on the topics in before but not in after.
  void ClearRetained(const std::set<std::string>& before, const std::set<std::string>& after);
  // Clears every retained topic and discovery config of a house no longer in present.
  void ForgetRemovedHouses(const std::set<std::string>& present);
  bool Publish(const std::string& topic, const std::string& payload, bool retain);
  void Report();

  service::Service* const service_;
  service::Automation* const automation_;
  const MqttOptions options_;
  const MqttTopics topics_;
  const Log log_;
  mosquitto* mosq_ = nullptr;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::thread publisher_;
  std::thread network_;  // connects, reconnects with backoff, runs mosquitto_loop
  std::mutex network_mutex_;
  std::condition_variable network_wake_;  // stopping: cut a backoff wait short
  std::atomic<bool> stopping_{false};
  std::atomic<bool> connected_{false};
  std::atomic<bool> connected_once_{false};  // a CONNACK since the network thread last looked
  std::atomic<std::chrono::steady_clock::time_point> stop_deadline_{};

  std::mutex publish_mutex_;
  std::condition_variable publish_wake_;
  bool publish_all_ = true;       // GUARDED_BY(publish_mutex_): republish everything
  bool publish_changed_ = false;  // GUARDED_BY(publish_mutex_): a command ran
  bool discovery_due_ = true;     // GUARDED_BY(publish_mutex_)
  // Publisher thread only: what each topic last carried, and which houses were announced.
  std::map<std::string, std::string> last_published_;
  // The snapshot itself, not its address: a freed snapshot's address can come back for the
  // next one, and an address compare would then skip a change.
  std::map<std::string, std::shared_ptr<const service::HouseSnapshot>> last_snapshot_;
  std::map<std::string, int64_t> last_kpi_step_;
  std::set<std::string> skipped_houses_;
  // Publisher thread only: per house, what the broker holds retained for it (kept across
  // reconnects, unlike last_published_), so a deleted room or house can be removed.
  struct RetainedTopics {
    std::weak_ptr<service::HouseRuntime> runtime;  // the one announced (expired: replaced)
    std::set<std::string> discovery;
    std::set<std::string> actuation;
    std::set<std::string> outputs;  // setpoints, budget, state, references, grid_limits, step, kpis
  };
  std::map<std::string, RetainedTopics> retained_;

  std::mutex report_mutex_;
  service::MqttReport report_;  // GUARDED_BY(report_mutex_)
};

}  // namespace heatmpc::cli
