#include "server/automation/mqtt_bridge.h"

#include <mosquitto.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/common/time.h"
#include "server/automation/home_assistant.h"
#include "server/automation/mqtt_actuation.h"
#include "service/history.h"
#include "service/wire_grid_limits.h"
#include "service/wire_output.h"

namespace heatmpc::cli {
namespace {

using nlohmann::json;

// Commands are subscribed with QoS 1 (in a persistent session: nothing acknowledged is
// lost). Outputs go out with QoS 0: they are state, republished whole at every
// (re)connection and whenever they change, so nothing piles up in libmosquitto's outgoing
// queue while the broker is away.
constexpr int kQos = 1;
constexpr int kOutputQos = 0;

int64_t WallNow() { return static_cast<int64_t>(std::time(nullptr)); }

void InitLibraryOnce() {
  static std::once_flag once;
  std::call_once(once, [] { mosquitto_lib_init(); });
}

// {"time", "source", "reason", "stale", "notes", "computed_at"}: the step's source and reason.
json StepJson(const json& setpoints) {
  json step = json::object();
  for (const char* key : {"time", "source", "reason", "stale", "notes", "computed_at"}) {
    step[key] = setpoints.contains(key) ? setpoints[key] : json(nullptr);
  }
  return step;
}

}  // namespace

FieldProblems MqttOptions::Validate() const {
  FieldProblems problems;
  if (host.empty()) return {};  // no bridge: nothing to check
  if (port < 1 || port > 65535) problems.push_back({"mqtt-port", "must be 1-65535"});
  if (client_id.empty() || client_id.size() > 23 * 10)
    problems.push_back({"mqtt-client-id", "1-230 characters"});
  if (!IsTopicLevel(topic_prefix))
    problems.push_back({"mqtt-prefix", "one topic level, no '/', '+' or '#'"});
  if (!discovery_prefix.empty() && !IsTopicLevel(discovery_prefix)) {
    problems.push_back({"mqtt-discovery-prefix", "one topic level, no '/', '+' or '#'"});
  }
  if (keepalive_s < 5 || keepalive_s > 3600)
    problems.push_back({"mqtt-keepalive-s", "must be 5-3600"});
  if (reconnect_min_s < 1 || reconnect_max_s < reconnect_min_s) {
    problems.push_back({"reconnect_min_s, reconnect_max_s", "1 <= min <= max"});
  }
  if (workers < 1 || workers > 64) problems.push_back({"workers", "1-64"});
  if (!tls_cert_file.empty() != !tls_key_file.empty()) {
    problems.push_back({"mqtt-tls-cert, mqtt-tls-key", "give both or neither"});
  }
  if (!tls_cert_file.empty() && tls_ca_file.empty())
    problems.push_back({"mqtt-tls-cert", "needs mqtt-tls-ca-file"});
  if (password.size() > 0 && username.empty())
    problems.push_back({"mqtt-password-file", "needs mqtt-username"});
  return problems;
}

MqttBridge::MqttBridge(service::Service* service, service::Automation* automation,
                       MqttOptions options, Log log)
    : service_(service),
      automation_(automation),
      options_(std::move(options)),
      topics_{options_.topic_prefix},
      log_(std::move(log)) {
  report_.enabled = true;
  report_.broker = options_.host + ":" + std::to_string(options_.port);
}

MqttBridge::~MqttBridge() { Stop(); }

Status MqttBridge::Start() {
  InitLibraryOnce();
  // clean_session = false: the broker keeps subscriptions and queues QoS 1 commands while
  // the bridge is away.
  mosq_ = mosquitto_new(options_.client_id.c_str(), false, this);
  if (mosq_ == nullptr) return Internal("mosquitto_new failed");
  mosquitto_int_option(mosq_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311);
  mosquitto_connect_callback_set(mosq_, &MqttBridge::OnConnect);
  mosquitto_disconnect_callback_set(mosq_, &MqttBridge::OnDisconnect);
  mosquitto_message_callback_set(mosq_, &MqttBridge::OnMessage);
  const std::string offline = "offline";
  mosquitto_will_set(mosq_, topics_.Availability().c_str(), static_cast<int>(offline.size()),
                     offline.data(), kQos, true);
  if (!options_.username.empty()) {
    mosquitto_username_pw_set(mosq_, options_.username.c_str(),
                              options_.password.empty() ? nullptr : options_.password.c_str());
  }
  if (!options_.tls_ca_file.empty()) {
    const int rc = mosquitto_tls_set(
        mosq_, options_.tls_ca_file.c_str(), nullptr,
        options_.tls_cert_file.empty() ? nullptr : options_.tls_cert_file.c_str(),
        options_.tls_key_file.empty() ? nullptr : options_.tls_key_file.c_str(), nullptr);
    if (rc != MOSQ_ERR_SUCCESS) {
      return InvalidArgument(std::string("MQTT TLS settings: ") + mosquitto_strerror(rc));
    }
    if (options_.tls_insecure) mosquitto_tls_insecure_set(mosq_, true);
  }
  // The network thread below, not mosquitto_loop_start: libmosquitto's own loop does not
  // retry a first connection that failed (a broker that starts after heatmpc).
  mosquitto_threaded_set(mosq_, true);
  for (int i = 0; i < options_.workers; ++i) {
    workers_.push_back(std::make_unique<Worker>());
    Worker* w = workers_.back().get();
    w->thread = std::thread([this, w] { RunWorker(w); });
  }
  publisher_ = std::thread([this] { RunPublisher(); });
  network_ = std::thread([this] { RunNetwork(); });
  Report();
  return Status::Ok();
}

void MqttBridge::RunNetwork() {
  int delay_s = options_.reconnect_min_s;
  bool socket_up = false;
  int failures = 0;  // connection attempts that failed since the last connection
  auto wait = [&](int seconds) {
    std::unique_lock<std::mutex> lock(network_mutex_);
    network_wake_.wait_for(lock, std::chrono::seconds(seconds), [&] { return stopping_.load(); });
  };
  while (true) {
    if (stopping_ && (!socket_up || std::chrono::steady_clock::now() > stop_deadline_.load())) {
      return;
    }
    if (connected_once_.exchange(false)) {
      delay_s = options_.reconnect_min_s;
      failures = 0;
    }
    if (!socket_up) {
      if (stopping_) return;
      const int rc =
          mosquitto_connect(mosq_, options_.host.c_str(), options_.port, options_.keepalive_s);
      if (rc == MOSQ_ERR_SUCCESS) {
        socket_up = true;  // the broker's CONNACK arrives in the loop (Connected)
        continue;
      }
      const std::string why =
          rc == MOSQ_ERR_ERRNO ? std::string(std::strerror(errno)) : mosquitto_strerror(rc);
      if (failures++ == 0) {
        log_(1, "MQTT: cannot reach " + report_.broker + " (" + why +
                    "); retrying with backoff up to " + std::to_string(options_.reconnect_max_s) +
                    " s");
      }
      {
        std::lock_guard<std::mutex> lock(report_mutex_);
        report_.last_error = "connect: " + why;
      }
      Report();
      wait(delay_s);
      delay_s = std::min(2 * delay_s, options_.reconnect_max_s);
      continue;
    }
    const int rc = mosquitto_loop(mosq_, 100, 1);
    if (rc != MOSQ_ERR_SUCCESS) {
      socket_up = false;  // Disconnected has run (the library calls it)
      if (stopping_) return;
      wait(delay_s);
      delay_s = std::min(2 * delay_s, options_.reconnect_max_s);
    }
  }
}

void MqttBridge::Stop() {
  if (mosq_ == nullptr) return;
  stop_deadline_ = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  if (stopping_.exchange(true)) return;
  // A clean disconnect sends no last will: say "offline" first (the network thread sends
  // both before it ends).
  Publish(topics_.Availability(), "offline", true);
  mosquitto_disconnect(mosq_);
  network_wake_.notify_all();
  // The commands already received (acknowledged to the broker) still run.
  for (auto& w : workers_) {
    { std::lock_guard<std::mutex> lock(w->mutex); }
    w->ready.notify_all();
    w->room.notify_all();
  }
  for (auto& w : workers_) {
    if (w->thread.joinable()) w->thread.join();
  }
  publish_wake_.notify_all();
  if (publisher_.joinable()) publisher_.join();
  if (network_.joinable()) network_.join();
  mosquitto_destroy(mosq_);
  mosq_ = nullptr;
}

void MqttBridge::OnConnect(mosquitto*, void* self, int rc) {
  static_cast<MqttBridge*>(self)->Connected(rc);
}
void MqttBridge::OnDisconnect(mosquitto*, void* self, int rc) {
  static_cast<MqttBridge*>(self)->Disconnected(rc);
}
void MqttBridge::OnMessage(mosquitto*, void* self, const mosquitto_message* m) {
  static_cast<MqttBridge*>(self)->Received(
      m->topic ? m->topic : "",
      std::string(static_cast<const char*>(m->payload), static_cast<size_t>(m->payloadlen)),
      m->retain);
}

void MqttBridge::Connected(int rc) {
  if (rc != 0) {
    const std::string why = mosquitto_connack_string(rc);
    log_(2, "MQTT: broker " + report_.broker + " refused the connection: " + why);
    std::lock_guard<std::mutex> lock(report_mutex_);
    report_.last_error = "connect refused: " + why;
    return;
  }
  for (const std::string& sub : CommandTopicPatterns(topics_)) {
    mosquitto_subscribe(mosq_, nullptr, sub.c_str(), kQos);
  }
  if (!options_.discovery_prefix.empty()) {
    // Home Assistant's birth message: announce again when it (re)starts.
    mosquitto_subscribe(mosq_, nullptr, (options_.discovery_prefix + "/status").c_str(), kQos);
  }
  connected_ = true;
  connected_once_ = true;  // the network thread resets its backoff
  Publish(topics_.Availability(), "online", true);
  {
    std::lock_guard<std::mutex> lock(report_mutex_);
    ++report_.connects_total;
    report_.last_connect_s = WallNow();
    report_.last_error.clear();
  }
  log_(0, "MQTT: connected to " + report_.broker + " as '" + options_.client_id + "'");
  {
    std::lock_guard<std::mutex> lock(publish_mutex_);
    publish_all_ = true;
    discovery_due_ = true;
  }
  publish_wake_.notify_all();
  Report();
}

void MqttBridge::Disconnected(int rc) {
  connected_ = false;
  {
    std::lock_guard<std::mutex> lock(report_mutex_);
    ++report_.disconnects_total;
    if (rc != 0) report_.last_error = "connection lost: " + std::string(mosquitto_strerror(rc));
  }
  if (!stopping_) {
    log_(1, "MQTT: connection to " + report_.broker + " lost (" + mosquitto_strerror(rc) +
                "); reconnecting with backoff");
  }
  Report();
}

void MqttBridge::Received(const std::string& topic, const std::string& payload, bool retained) {
  {
    std::lock_guard<std::mutex> lock(report_mutex_);
    ++report_.messages_received_total;
  }
  if (!options_.discovery_prefix.empty() && topic == options_.discovery_prefix + "/status") {
    if (payload == "online") {
      std::lock_guard<std::mutex> lock(publish_mutex_);
      discovery_due_ = true;
      publish_all_ = true;
    }
    publish_wake_.notify_all();
    return;
  }
  if (!IsCommandTopic(topics_, topic)) return;
  const std::string house_id =
      topic.substr(topics_.prefix.size() + 1,
                   topic.find('/', topics_.prefix.size() + 1) - topics_.prefix.size() - 1);
  if (retained) {
    // A retained command is replayed by the broker at every subscription: running it
    // again could undo later changes, so it never runs.
    json body = {{"topic", topic},
                 {"http_status", 409},
                 {"error",
                  {{"code", "retained_command"},
                   {"message",
                    "commands must be published without the retain flag; a retained "
                    "command replayed at subscription is ignored"},
                   {"field", nullptr}}}};
    Publish(topics_.House(house_id, "error"), body.dump(), false);
    return;
  }
  Worker* w = workers_[std::hash<std::string>{}(house_id) % workers_.size()].get();
  std::unique_lock<std::mutex> lock(w->mutex);
  // Back-pressure instead of loss: a full queue holds up the network loop (the broker
  // then keeps the rest of the acknowledged-to-publisher commands).
  w->room.wait(lock, [&] { return w->queue.size() < options_.queue_limit || stopping_; });
  w->queue.push_back({topic, payload});
  lock.unlock();
  w->ready.notify_one();
}

void MqttBridge::RunWorker(Worker* w) {
  while (true) {
    Command command;
    {
      std::unique_lock<std::mutex> lock(w->mutex);
      w->ready.wait(lock, [&] { return !w->queue.empty() || stopping_; });
      if (w->queue.empty()) return;  // stopping and drained
      command = std::move(w->queue.front());
      w->queue.pop_front();
    }
    w->room.notify_one();
    MqttReply reply =
        HandleCommand(service_, topics_, options_.limits, command.topic, command.payload);
    {
      std::lock_guard<std::mutex> lock(report_mutex_);
      ++(reply.ok ? report_.commands_accepted_total : report_.commands_rejected_total);
    }
    if (!reply.topic.empty()) Publish(reply.topic, reply.payload, false);
    {
      std::lock_guard<std::mutex> lock(publish_mutex_);
      publish_changed_ = true;
    }
    publish_wake_.notify_all();
    Report();
  }
}

void MqttBridge::RunPublisher() {
  while (!stopping_) {
    bool all = false, discovery = false;
    {
      std::unique_lock<std::mutex> lock(publish_mutex_);
      publish_wake_.wait_for(lock, std::chrono::milliseconds(options_.publish_poll_ms), [&] {
        return stopping_ || (connected_ && (publish_all_ || publish_changed_ || discovery_due_));
      });
      if (stopping_) return;
      if (!connected_) continue;
      all = publish_all_;
      discovery = discovery_due_;
      publish_all_ = publish_changed_ = discovery_due_ = false;
    }
    if (all) {
      last_published_.clear();
      last_snapshot_.clear();
      last_kpi_step_.clear();
    }
    std::set<std::string> present;
    for (const auto& house : service_->Houses()) {
      present.insert(house->house().id);
      PublishHouse(house, discovery);
    }
    ForgetRemovedHouses(present);
    Report();
  }
}

void MqttBridge::ClearRetained(const std::set<std::string>& before,
                               const std::set<std::string>& after) {
  for (const std::string& topic : before) {
    // An empty retained message deletes the broker's retained one (and, for a discovery
    // config, the Home Assistant entity).
    if (after.count(topic)) continue;
    Publish(topic, "", true);
    // A house or room of the same id later must publish its topics again.
    last_published_.erase(topic);
  }
}

void MqttBridge::ForgetRemovedHouses(const std::set<std::string>& present) {
  for (auto it = retained_.begin(); it != retained_.end();) {
    if (present.count(it->first)) {
      ++it;
      continue;
    }
    // A deleted house: its entities leave Home Assistant and its topics the broker.
    std::set<std::string> all = it->second.discovery;
    all.insert(it->second.actuation.begin(), it->second.actuation.end());
    all.insert(it->second.outputs.begin(), it->second.outputs.end());
    ClearRetained(all, {});
    log_(0, "MQTT: house '" + it->first + "' is gone: its retained topics and discovery removed");
    last_snapshot_.erase(it->first);
    last_kpi_step_.erase(it->first);
    it = retained_.erase(it);
  }
}

void MqttBridge::PublishHouse(const std::shared_ptr<service::HouseRuntime>& runtime,
                              bool discovery) {
  const service::HouseRuntime& house = *runtime;
  const HouseConfig& config = house.house();
  if (!IsTopicLevel(config.id)) {
    if (skipped_houses_.insert(config.id).second) {
      log_(1, "MQTT: house '" + config.id +
                  "' is not bridged: its id cannot be a topic level ('/', '+', '#')");
    }
    return;
  }
  const bool announced = last_snapshot_.count(config.id) > 0;
  RetainedTopics& retained = retained_[config.id];
  // A replaced house (PUT .../houses/H: rooms added or deleted) is a new runtime: announce
  // it again and remove the entities of rooms it no longer has.
  const bool replaced = retained.runtime.lock() != runtime;
  retained.runtime = runtime;
  if (!options_.discovery_prefix.empty() && (discovery || !announced || replaced)) {
    std::set<std::string> now;
    for (const DiscoveryMessage& m :
         HomeAssistantDiscovery(config, topics_, options_.discovery_prefix, options_.version)) {
      Publish(m.topic, m.payload.dump(), true);
      now.insert(m.topic);
    }
    ClearRetained(retained.discovery, now);
    retained.discovery = std::move(now);
  }
  auto snapshot = house.snapshot();
  // Setpoints are judged at read time (they go stale when data stop, with no new snapshot),
  // so they are re-rendered at every poll and published when they differ.
  const json setpoints = service::SetpointsJson(*snapshot, config, service_->options().now_s());
  const std::string setpoints_text = setpoints.dump();
  if (announced && last_snapshot_[config.id] == snapshot &&
      last_published_[topics_.House(config.id, "setpoints")] == setpoints_text) {
    return;
  }
  last_snapshot_[config.id] = snapshot;
  const std::pair<std::string, std::string> topics[] = {
      {"setpoints", setpoints.dump()},
      {"budget", service::BudgetJson(snapshot->plan, snapshot->plan_computed_wall_s).dump()},
      {"state", service::StateJson(*snapshot, config).dump()},
      {"references", service::ReferencesJson(*snapshot, config).dump()},
      // What is in force (GET .../grid-limits): its 48 h window moves with each step.
      {"grid_limits", service::GridLimitsResourceJson(*snapshot, config).dump()},
      {"step", StepJson(setpoints).dump()}};
  for (const auto& [leaf, payload] : topics) {
    const std::string topic = topics_.House(config.id, leaf);
    retained.outputs.insert(topic);
    auto it = last_published_.find(topic);
    if (it != last_published_.end() && it->second == payload) continue;
    if (Publish(topic, payload, true)) last_published_[topic] = payload;
  }
  // One topic per output of the actuation profile, with each new setpoint; a topic of a
  // profile no longer in use is cleared, so nothing acts on a stale command.
  std::set<std::string> actuation_now;
  for (const MqttMessage& m : ActuationMessages(topics_, config.id, setpoints.at("actuation"))) {
    actuation_now.insert(m.topic);
    auto it = last_published_.find(m.topic);
    if (it != last_published_.end() && it->second == m.payload) continue;
    if (Publish(m.topic, m.payload, true)) last_published_[m.topic] = m.payload;
  }
  ClearRetained(retained.actuation, actuation_now);
  retained.actuation = std::move(actuation_now);
  // KPIs of the house clock's UTC day so far, once per control step.
  const int64_t step_s = snapshot->last_step_s;
  auto kpi = last_kpi_step_.find(config.id);
  if (kpi == last_kpi_step_.end() || kpi->second != step_s) {
    // [start of the day, end of the last stepped slot): the slot just stepped counts. Before
    // the first step an empty window: every figure null, but the topic exists.
    const int64_t from_s = step_s - step_s % 86400;
    const int64_t to_s =
        step_s == 0 ? 0
                    : std::min(from_s + 86400,
                               step_s + static_cast<int64_t>(config.comfort_mpc.sample_time_s));
    auto kpis = service::ComputeKpis(service_->store(), house.HouseWithTariffs(), from_s, to_s,
                                     service_->options().comfort_band_k,
                                     2.0 * config.comfort_mpc.sample_time_s);
    if (kpis.ok()) {
      json body = service::KpisJson(*kpis, config);
      body["from"] = FormatTime(from_s);
      body["to"] = FormatTime(to_s);
      retained.outputs.insert(topics_.House(config.id, "kpis"));
      if (Publish(topics_.House(config.id, "kpis"), body.dump(), true)) {
        last_kpi_step_[config.id] = step_s;
      }
    }
  }
}

bool MqttBridge::Publish(const std::string& topic, const std::string& payload, bool retain) {
  if (mosq_ == nullptr) return false;
  const int rc = mosquitto_publish(mosq_, nullptr, topic.c_str(), static_cast<int>(payload.size()),
                                   payload.data(), kOutputQos, retain);
  if (rc != MOSQ_ERR_SUCCESS) return false;
  std::lock_guard<std::mutex> lock(report_mutex_);
  ++report_.publishes_total;
  return true;
}

void MqttBridge::Report() {
  if (automation_ == nullptr) return;
  service::MqttReport copy;
  {
    std::lock_guard<std::mutex> lock(report_mutex_);
    report_.connected = connected_;
    copy = report_;
  }
  automation_->ReportMqtt(copy);
}

}  // namespace heatmpc::cli
