// heatmpc bench mqtt: the house controlled end to end through an MQTT broker, as a Home
// Assistant installation would do it (docs/home-automation.md, "End to end through MQTT").
//
// Two programs meet only at the broker:
// * heatmpc itself: `heatmpc serve --mqtt-host ...` started as a child process on the
//   house file with the commissioned actuation profile, its own data folder, a topic prefix
//   of its own and Home Assistant discovery off;
// * the device simulator here, which plays the house's hardware and its home-automation
//   system: it publishes the forecasts, the references and one measurement per slot on
//   heatmpc's command topics (sensor values as strings, the way Home Assistant's states
//   are), reads heatmpc's actuation topics for the house's profile (ON/OFF relays, numbers)
//   and drives the plant twin (core/sim/plant.h) with what they say, as the pump, its
//   SG-Ready or enable relay, the room relays or thermostats would.
// The plant runs under RunClosedLoop (core/sim/closed_loop.h) with the options of
// `heatmpc simulate`, so `heatmpc simulate --controller mpc --heat-pump-profile P --days N`
// is the same house, weather, prices and noise with the controller in the same process.
//
// Simulated time runs as fast as the loop allows, so the simulator has to know when
// heatmpc has answered a slot: it waits for the answer of each command on P/H/result and
// then until P/H/setpoints is of the slot and every actuation topic carries the payload
// that setpoint gives. The commands applied are read from the actuation topics only.
#include <mosquitto.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/control/controller.h"
#include "core/io/house_file.h"
#include "core/io/scenario_files.h"
#include "core/sim/actuation_comparison.h"
#include "core/sim/closed_loop.h"
#include "server/automation/mqtt_actuation.h"
#include "server/automation/mqtt_topics.h"
#include "server/bench.h"
#include "server/cli.h"
#include "server/commands.h"
#include "server/forecast_bodies.h"
#include "server/resources.h"
#include "service/wire_output.h"

namespace heatmpc::cli {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct BenchMqttOptions {
  std::string house;  // house file; empty: the default house
  std::string host = "127.0.0.1";
  int port = 1883;
  std::string heat_pump_profile = "supply_setpoint";
  std::string valve_profile = "relays";
  int days = 1;
  double hours = 0.0;  // > 0: this many simulated hours instead of --days (the test's form)
  long long seed = 1;
  double perturbation = 0.1;     // as simulate's --perturbation
  double slot_timeout_s = 60.0;  // longest wait for heatmpc's answer to one slot
  std::string prefix;            // empty: heatmpc-bench-<pid>
  // Faults of the hardware, from fault_after_h into the run: these rooms' valves stay
  // closed whatever they are told; the pump ignores its SG-Ready relays (state 2).
  std::vector<std::string> stuck_valves;
  bool ignores_sg_ready = false;
  double fault_after_h = 6.0;
};

// What heatmpc reported through the setpoints' `following` block: the first slot each
// actuator was reported not following, and why.
struct Alarm {
  int64_t first_s = 0;
  std::optional<int64_t> since_s;  // when the mismatch it reports began, as heatmpc says
  double mismatched_s = 0.0;       // the time told otherwise it reports, as heatmpc says
  std::string reason;
};

// A broker client of the device: the last payload on every topic it subscribed to, and
// every answer on P/H/result and P/H/error in the order they came.
class DeviceLink {
 public:
  DeviceLink() = default;
  ~DeviceLink() {
    if (mosq_ == nullptr) return;
    mosquitto_disconnect(mosq_);
    mosquitto_loop_stop(mosq_, true);
    mosquitto_destroy(mosq_);
  }
  DeviceLink(const DeviceLink&) = delete;
  DeviceLink& operator=(const DeviceLink&) = delete;

  Status Connect(const std::string& host, int port, const std::string& client_id,
                 std::vector<std::string> subscriptions, std::string result_topic,
                 std::string error_topic) {
    subscriptions_ = std::move(subscriptions);
    result_topic_ = std::move(result_topic);
    error_topic_ = std::move(error_topic);
    mosq_ = mosquitto_new(client_id.c_str(), true, this);
    if (mosq_ == nullptr) return Internal("mosquitto_new failed");
    mosquitto_int_option(mosq_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V311);
    mosquitto_connect_callback_set(mosq_, [](mosquitto* m, void* self, int rc) {
      if (rc != 0) return;
      for (const std::string& s : static_cast<DeviceLink*>(self)->subscriptions_) {
        mosquitto_subscribe(m, nullptr, s.c_str(), 1);
      }
    });
    mosquitto_message_callback_set(mosq_, [](mosquitto*, void* self, const mosquitto_message* m) {
      static_cast<DeviceLink*>(self)->Received(
          m->topic ? m->topic : "",
          std::string(static_cast<const char*>(m->payload), static_cast<size_t>(m->payloadlen)));
    });
    const int rc = mosquitto_connect(mosq_, host.c_str(), port, 30);
    if (rc != MOSQ_ERR_SUCCESS) {
      return Unavailable("cannot reach the broker " + host + ":" + std::to_string(port) + ": " +
                         (rc == MOSQ_ERR_ERRNO ? std::strerror(errno) : mosquitto_strerror(rc)));
    }
    mosquitto_loop_start(mosq_);
    return Status::Ok();
  }
  // QoS 1, never retained (a retained command is refused).
  bool Publish(const std::string& topic, const std::string& payload) {
    ++published_;
    return mosquitto_publish(mosq_, nullptr, topic.c_str(), static_cast<int>(payload.size()),
                             payload.data(), 1, false) == MOSQ_ERR_SUCCESS;
  }
  // Waits until pred() holds (called with the lock held) or timeout_s passed.
  template <typename Pred>
  bool WaitFor(double timeout_s, Pred pred) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                             [&] { return pred(); });
  }
  // GUARDED_BY(mutex_): read only inside WaitFor's predicate or under Lock().
  std::optional<std::string> LastLocked(const std::string& topic) const {
    auto it = last_.find(topic);
    if (it == last_.end()) return std::nullopt;
    return it->second;
  }
  std::unique_lock<std::mutex> Lock() { return std::unique_lock<std::mutex>(mutex_); }
  const std::vector<json>& ResultsLocked() const { return results_; }
  const std::vector<std::string>& ErrorsLocked() const { return errors_; }
  long long published() const { return published_; }
  long long actuation_messages() {
    std::lock_guard<std::mutex> lock(mutex_);
    return actuation_messages_;
  }

 private:
  void Received(const std::string& topic, const std::string& payload) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_[topic] = payload;
      if (topic == result_topic_) {
        results_.push_back(json::parse(payload, nullptr, false));
      } else if (topic == error_topic_) {
        errors_.push_back(payload);
      } else if (topic.find("/actuation/") != std::string::npos) {
        ++actuation_messages_;
      }
    }
    changed_.notify_all();
  }

  mosquitto* mosq_ = nullptr;
  std::vector<std::string> subscriptions_;
  std::string result_topic_, error_topic_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, std::string> last_;  // GUARDED_BY(mutex_)
  std::vector<json> results_;                // GUARDED_BY(mutex_)
  std::vector<std::string> errors_;          // GUARDED_BY(mutex_)
  long long actuation_messages_ = 0;         // GUARDED_BY(mutex_)
  long long published_ = 0;                  // the simulation thread only
};

// A sensor's value as Home Assistant's state holds it: a string.
std::string HaState(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

// The measurement as Home Assistant's measurement blueprint sends it
// (examples/home-assistant/heatmpc_post_measurements.yaml): every number a state string,
// a valve "on"/"off", the time as Python's isoformat() ("+00:00").
json HaMeasurement(Measurement m, const HouseConfig& house, int64_t time_s) {
  m.time_s = time_s;
  json body = service::MeasurementToJson(m, house);
  std::string time = FormatTime(time_s);
  if (!time.empty() && time.back() == 'Z') time = time.substr(0, time.size() - 1) + "+00:00";
  body["time"] = time;
  for (auto& [key, value] : body.items()) {
    if (value.is_number()) {
      // Pyranometers read slightly negative at night; a state is never below 0 W/m2.
      const double v =
          key == "solar_irradiance_w_m2" ? std::max(0.0, value.get<double>()) : value.get<double>();
      value = HaState(v, key.find("_w") != std::string::npos ? 0 : 2);
    } else if (value.is_object()) {
      for (auto& [room, v] : value.items()) {
        if (v.is_boolean()) {
          v = v.get<bool>() ? "on" : "off";
        } else if (v.is_number()) {
          v = HaState(v.get<double>(), 2);
        }
      }
    }
  }
  return body;
}

std::optional<double> Number(const std::optional<std::string>& text) {
  if (!text || text->empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text->c_str(), &end);
  if (end == text->c_str() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}
std::optional<bool> OnOff(const std::optional<std::string>& text) {
  if (text && *text == "ON") return true;
  if (text && *text == "OFF") return false;
  return std::nullopt;
}

struct DeviceCounters {
  int slots = 0;
  int heat_pump_on_slots = 0;  // slots the hardware was told to run (enable or state)
  // Room-slots with the relay on, or with the thermostat's target above the room's reading
  // (it calls for heat).
  long long valve_open_room_slots = 0;
  std::map<std::string, int> sources;   // the setpoint's source -> slots
  std::vector<double> slot_ms;          // wall time from the measurement to the commands
  std::map<std::string, Alarm> alarms;  // actuator -> its first not_following report
  int not_following_slots = 0;          // slots whose setpoints said not_following
};

// The house's hardware and home-automation system, as a Controller the closed loop drives:
// each Step publishes what the sensors and services know and returns what the actuation
// topics then tell the hardware.
class MqttDevice : public Controller {
 public:
  MqttDevice(const HouseConfig& house, DeviceLink* link, MqttTopics topics, double timeout_s)
      : house_(house), link_(link), topics_(std::move(topics)), timeout_s_(timeout_s) {}

  std::string name() const override { return "mpc via mqtt"; }
  double period_s() const override { return 900.0; }
  const std::string& error() const { return error_; }
  const DeviceCounters& counters() const { return counters_; }

  Setpoints Step(int64_t time_s, const Measurement& latest, const Forecasts& forecasts,
                 const std::vector<double>& references_k) override {
    Setpoints idle;  // the hardware's idle state: pump off, circuits closed
    idle.time_s = time_s;
    idle.valid_until_s = time_s + 900;
    idle.source = SetpointSource::kFallback;
    idle.valves_open.assign(house_.rooms.size(), false);
    if (!error_.empty()) return idle;
    size_t expected = 0;
    {
      auto lock = link_->Lock();
      expected = link_->ResultsLocked().size();
    }
    auto send = [&](const std::string& leaf, const json& body) {
      if (!link_->Publish(topics_.House(house_.id, leaf), body.dump())) {
        error_ = "publishing on " + leaf + " failed";
      }
      ++expected;
    };
    if (time_s % 3600 == 0 || first_) PublishForecasts(forecasts, time_s, send);
    if (references_k != references_sent_k_) {
      json rooms = json::object();
      for (size_t i = 0; i < house_.rooms.size() && i < references_k.size(); ++i) {
        rooms[house_.rooms[i].id] = std::round(CelsiusFromKelvin(references_k[i]) * 100.0) / 100.0;
      }
      send("references/set", {{"rooms", rooms}});
      references_sent_k_ = references_k;
    }
    first_ = false;
    const auto t0 = Clock::now();
    send("measurements", HaMeasurement(latest, house_, time_s));
    if (!error_.empty()) return idle;

    // Every command answered (or one refused: the run stops, naming it).
    const bool answered = link_->WaitFor(timeout_s_, [&] {
      return link_->ResultsLocked().size() >= expected || !link_->ErrorsLocked().empty();
    });
    std::map<std::string, std::string> topics;
    json setpoints;
    {
      auto lock = link_->Lock();
      if (!link_->ErrorsLocked().empty()) {
        error_ = "heatmpc refused a command: " + link_->ErrorsLocked().front();
        return idle;
      }
      if (!answered) {
        error_ = "no answer on " + topics_.House(house_.id, "result") + " within " +
                 std::to_string(timeout_s_) + " s at " + FormatTime(time_s);
        return idle;
      }
      const json& last = link_->ResultsLocked().back();
      if (last.value("control_steps_run", 0) < 1) {
        error_ =
            "the measurement of " + FormatTime(time_s) + " ran no control step: " + last.dump();
        return idle;
      }
    }
    // heatmpc publishes the setpoint of the slot and then each actuation topic whose payload
    // changed; the slot is answered when they agree.
    const std::string slot_time = FormatTime(time_s);
    const std::string setpoints_topic = topics_.House(house_.id, "setpoints");
    const bool published = link_->WaitFor(timeout_s_, [&] {
      const std::optional<std::string> text = link_->LastLocked(setpoints_topic);
      if (!text || text->empty()) return false;
      json body = json::parse(*text, nullptr, false);
      if (!body.is_object() || body.value("time", std::string()) != slot_time) return false;
      for (const MqttMessage& m : ActuationMessages(topics_, house_.id, body.at("actuation"))) {
        if (link_->LastLocked(m.topic) != m.payload) return false;
      }
      setpoints = std::move(body);
      return true;
    });
    if (!published) {
      error_ = "the actuation topics of " + slot_time + " did not arrive within " +
               std::to_string(timeout_s_) + " s";
      return idle;
    }
    counters_.slot_ms.push_back(
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    RecordFollowing(setpoints, time_s);
    Setpoints sp = FromActuationTopics(idle, latest);
    sp.source = SourceOf(setpoints.value("source", std::string()));
    ++counters_.sources[setpoints.value("source", std::string("?"))];
    ++counters_.slots;
    return sp;
  }

 private:
  // The `following` block as Home Assistant's not_following binary sensor reads it.
  void RecordFollowing(const json& setpoints, int64_t time_s) {
    const json following = setpoints.value("following", json::object());
    if (following.value("status", std::string()) != "not_following") return;
    ++counters_.not_following_slots;
    for (const json& a : following.value("actuators", json::array())) {
      const std::string name = a.value("actuator", std::string("?"));
      if (counters_.alarms.count(name) == 0) {
        Alarm alarm{time_s, std::nullopt, a.value("mismatched_s", 0.0),
                    a.value("reason", std::string())};
        if (a.contains("since") && a.at("since").is_string()) {
          alarm.since_s = ParseTime(a.at("since").get<std::string>());
        }
        counters_.alarms[name] = alarm;
      }
    }
  }

  template <typename Send>
  void PublishForecasts(const Forecasts& forecasts, int64_t time_s, Send& send) {
    const ForecastBodies f = ForecastBodiesFor(forecasts, time_s);
    if (f.has_weather()) send("forecasts/weather/set", f.weather);
    if (f.has_prices()) send("forecasts/prices/set", f.prices);
    if (f.has_pv()) send("forecasts/pv/set", f.pv);
  }

  static SetpointSource SourceOf(const std::string& name) {
    for (SetpointSource s :
         {SetpointSource::kInitial, SetpointSource::kComfortMpc, SetpointSource::kFlexOff,
          SetpointSource::kFallback, SetpointSource::kRuleBased, SetpointSource::kExcitation}) {
      if (name == SetpointSourceName(s)) return s;
    }
    return SetpointSource::kFallback;
  }

  // What the hardware does with the actuation topics of the house's profile: a topic it
  // needs but that is absent or unreadable is its idle input (relay off, SG-Ready state 2,
  // thermostat target unchanged).
  Setpoints FromActuationTopics(Setpoints sp, const Measurement& latest) {
    auto lock = link_->Lock();
    const std::string base = topics_.House(house_.id, "actuation/");
    auto at = [&](const std::string& leaf) { return link_->LastLocked(base + leaf); };
    ActuationCommands& a = sp.actuation;
    const ActuationConfig& profile = house_.actuation;
    sp.supply_temperature_k = KelvinFromCelsius(house_.heat_pump.supply_temperature_min_c);
    switch (profile.heat_pump) {
      case HeatPumpActuation::kSupplySetpoint: {
        a.heat_pump_enable = OnOff(at("heat_pump/enable")).value_or(false);
        sp.heat_pump_on = *a.heat_pump_enable;
        if (auto c = Number(at("heat_pump/supply_temperature_c"))) {
          a.supply_setpoint_k = KelvinFromCelsius(*c);
          sp.supply_temperature_k = *a.supply_setpoint_k;
        }
        break;
      }
      case HeatPumpActuation::kHeatingCurveOffset:
        // heatmpc publishes no enable output for this profile (only the offset): the pump's
        // enable input is wired on, and it runs on its curve whenever water flows.
        a.heat_pump_enable = true;
        sp.heat_pump_on = true;
        if (auto k = Number(at("heat_pump/curve_offset_k"))) a.curve_offset_k = *k;
        if (auto c = Number(at("heat_pump/curve_supply_c"))) {
          sp.supply_temperature_k = KelvinFromCelsius(*c);
        }
        break;
      case HeatPumpActuation::kSgReady: {
        // The pump's two SG-Ready inputs (BWP): 1:0 lock, 0:0 normal, 0:1 on, 1:1 forced.
        const bool r1 = OnOff(at("heat_pump/relay_1")).value_or(false);
        const bool r2 = OnOff(at("heat_pump/relay_2")).value_or(false);
        a.sg_ready_state = r1 ? (r2 ? 4 : 1) : (r2 ? 3 : 2);
        sp.heat_pump_on = *a.sg_ready_state != 1;
        break;
      }
      case HeatPumpActuation::kEnableRelay:
        a.heat_pump_enable = OnOff(at("heat_pump/enable")).value_or(false);
        sp.heat_pump_on = *a.heat_pump_enable;
        break;
    }
    const size_t n = house_.rooms.size();
    for (size_t i = 0; i < n; ++i) {
      const std::string& room = house_.rooms[i].id;
      if (profile.valves == ValveActuation::kRelays) {
        const bool on = OnOff(at("rooms/" + room + "/valve")).value_or(false);
        a.relay_on.push_back(on);
        sp.valves_open[i] = on;
      } else {
        if (auto c = Number(at("rooms/" + room + "/target_c"))) target_c_[room] = *c;
        auto kept = target_c_.find(room);
        // A thermostat that never got a target keeps its own: the comfort reference.
        a.thermostat_target_k.push_back(KelvinFromCelsius(
            kept != target_c_.end() ? kept->second : house_.comfort.default_reference_c));
        // The thermostat decides; for the record, whether it calls at the reading.
        sp.valves_open[i] = i < latest.room_temperature_k.size() && latest.room_temperature_k[i] &&
                            a.thermostat_target_k.back() > *latest.room_temperature_k[i];
      }
    }
    if (sp.heat_pump_on) ++counters_.heat_pump_on_slots;
    for (bool on : sp.valves_open) counters_.valve_open_room_slots += on ? 1 : 0;
    return sp;
  }

  const HouseConfig& house_;
  DeviceLink* link_;
  const MqttTopics topics_;
  const double timeout_s_;
  bool first_ = true;
  std::vector<double> references_sent_k_;
  std::map<std::string, double> target_c_;
  std::string error_;
  DeviceCounters counters_;
};

// `heatmpc serve` as a child process: started on the house file, stopped with SIGTERM.
class ServeProcess {
 public:
  ~ServeProcess() { Stop(); }
  Status Start(const std::vector<std::string>& args, const std::string& log_path) {
    char exe[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) return Internal("cannot find this program (/proc/self/exe)");
    exe[n] = '\0';
    pid_ = fork();
    if (pid_ < 0) return Internal(std::string("fork: ") + std::strerror(errno));
    if (pid_ == 0) {
      if (std::FILE* log = std::fopen(log_path.c_str(), "w")) {
        dup2(fileno(log), STDOUT_FILENO);
        dup2(fileno(log), STDERR_FILENO);
      }
      std::vector<char*> argv = {exe};
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(exe, argv.data());
      _exit(127);
    }
    return Status::Ok();
  }
  bool Running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    return true;
  }
  void Stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    for (int i = 0; i < 100; ++i) {
      if (waitpid(pid_, nullptr, WNOHANG) == pid_) {
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

std::string Tail(const std::string& path, size_t bytes) {
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return text.size() > bytes ? text.substr(text.size() - bytes) : text;
}

// Every actuator heatmpc reported not following, when first and why, set against the
// faults injected. An alarm is
// * "fault": on a faulty actuator, after its fault began;
// * "consequence": on another actuator whose mismatch began after a fault did (a valve
//   stuck closed while it is the only circuit told to open leaves the pump no flow, so it
//   idles while told to run: the house really did not do what it was told);
// * "false": anything else, and every alarm of a run without faults.
// The pump that ignores SG-Ready does so from the start; the heat pump's alarm and the
// supply's both count as reporting it.
json FollowingReport(const HouseConfig& house, const BenchMqttOptions& o, int64_t start_s,
                     int64_t fault_s, const DeviceCounters& c) {
  std::map<std::string, int64_t> faults;  // actuator -> from when it is faulty
  for (const std::string& room : o.stuck_valves) faults["valve:" + room] = fault_s;
  if (o.ignores_sg_ready) faults["heat_pump"] = faults["supply"] = start_s;
  std::optional<int64_t> first_fault_s;
  for (const auto& [actuator, from_s] : faults) {
    first_fault_s = std::min(first_fault_s.value_or(from_s), from_s);
  }
  json reported = json::object();
  int false_alarms = 0;
  for (const auto& [actuator, alarm] : c.alarms) {
    auto fault = faults.find(actuator);
    const int64_t began_s = alarm.since_s.value_or(alarm.first_s);
    const char* kind = "false";
    if (fault != faults.end() && alarm.first_s >= fault->second) {
      kind = "fault";
    } else if (first_fault_s && began_s >= *first_fault_s) {
      kind = "consequence";
    }
    false_alarms += std::strcmp(kind, "false") == 0 ? 1 : 0;
    reported[actuator] = {
        {"kind", kind},
        {"first_reported", FormatTime(alarm.first_s)},
        {"hours_after_fault",
         fault != faults.end() ? json((alarm.first_s - fault->second) / 3600.0) : json(nullptr)},
        // When the house first did not do as told, and how long it had been told otherwise
        // when reported: not_following_after_s, or the quarter after it that samples it.
        {"mismatch_since", alarm.since_s ? json(FormatTime(*alarm.since_s)) : json(nullptr)},
        {"detected_after_s", alarm.mismatched_s},
        {"reason", alarm.reason}};
  }
  json missed = json::array();
  for (const std::string& room : o.stuck_valves) {
    if (c.alarms.count("valve:" + room) == 0) missed.push_back("valve:" + room);
  }
  if (o.ignores_sg_ready && c.alarms.count("heat_pump") == 0 && c.alarms.count("supply") == 0) {
    missed.push_back("heat_pump");
  }
  return {{"not_following_after_s", house.actuation.following.not_following_after_s},
          {"not_following_slots", c.not_following_slots},
          {"reported", reported},
          {"false_alarms", false_alarms},
          {"missed", missed}};
}

int RunBenchMqtt(const BenchMqttOptions& o) {
  constexpr const char* kCommand = "bench mqtt";
  HouseConfig house;
  if (!LoadHouseForCommand(kCommand, o.house.empty() ? DefaultHouseFile() : o.house, &house)) {
    return 1;
  }
  HeatPumpActuation pump = house.actuation.heat_pump;
  for (HeatPumpActuation p :
       {HeatPumpActuation::kSupplySetpoint, HeatPumpActuation::kHeatingCurveOffset,
        HeatPumpActuation::kSgReady, HeatPumpActuation::kEnableRelay}) {
    if (o.heat_pump_profile == HeatPumpActuationName(p)) pump = p;
  }
  ValveActuation valves = house.actuation.valves;
  for (ValveActuation v : {ValveActuation::kRelays, ValveActuation::kRoomThermostats}) {
    if (o.valve_profile == ValveActuationName(v)) valves = v;
  }
  // The commissioned profile, as `simulate --heat-pump-profile` builds it.
  house.actuation = CommissionedActuation(house, pump, valves);
  if (FieldProblems problems = ValidateHouse(house); !problems.empty()) {
    std::fprintf(stderr, "heatmpc %s: profile: %s: %s\n", kCommand, problems.front().path.c_str(),
                 problems.front().message.c_str());
    return 2;
  }
  if (!IsTopicLevel(house.id)) {
    return UsageError(kCommand, "the house id '" + house.id + "' cannot be a topic level");
  }

  ScenarioRequest request;
  request.days = o.hours > 0.0 ? static_cast<int>(std::ceil(o.hours / 24.0)) : o.days;
  request.seed = static_cast<uint64_t>(o.seed);
  request.shared_data_dir = ScenarioDataDir();
  StatusOr<Scenario> scenario = BuildScenario(request, house);
  if (!scenario.ok()) {
    std::fprintf(stderr, "heatmpc %s: scenario: %s\n", kCommand,
                 scenario.status().message().c_str());
    return 1;
  }
  if (o.hours > 0.0) {
    scenario->end_time_s =
        scenario->start_time_s + static_cast<int64_t>(std::llround(o.hours * 3600.0));
  }

  // heatmpc's side: its own folder, house file, prefix and client id, so it meets nothing
  // else on the broker.
  const std::string tag = "heatmpc-bench-" + std::to_string(getpid());
  const std::string prefix = o.prefix.empty() ? tag : o.prefix;
  if (!IsTopicLevel(prefix)) return UsageError(kCommand, "--mqtt-prefix: one topic level");
  std::error_code ec;
  const std::filesystem::path work =
      std::filesystem::temp_directory_path(ec) / (tag + "-" + std::to_string(std::time(nullptr)));
  std::filesystem::create_directories(work / "data", ec);
  if (ec) {
    std::fprintf(stderr, "heatmpc %s: cannot create %s: %s\n", kCommand, work.c_str(),
                 ec.message().c_str());
    return 1;
  }
  struct RemoveWork {
    std::filesystem::path path;
    ~RemoveWork() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  } remove_work{work};
  const std::string house_file = (work / "house.json").string();
  std::ofstream(house_file) << HouseToJson(house);
  const std::string serve_log = (work / "serve.log").string();
  ServeProcess serve;
  if (Status s = serve.Start(
          {"serve", "--listen", "127.0.0.1:0", "--data-dir", (work / "data").string(), "--replay",
           "--house", house_file, "--mqtt-host", o.host, "--mqtt-port", std::to_string(o.port),
           "--mqtt-prefix", prefix, "--mqtt-client-id", tag, "--mqtt-discovery-prefix", ""},
          serve_log);
      !s.ok()) {
    std::fprintf(stderr, "heatmpc %s: %s\n", kCommand, s.message().c_str());
    return 1;
  }

  const MqttTopics topics{prefix};
  DeviceLink link;
  mosquitto_lib_init();
  if (Status s = link.Connect(o.host, o.port, tag + "-device",
                              {topics.Availability(), topics.House(house.id, "setpoints"),
                               topics.House(house.id, "result"), topics.House(house.id, "error"),
                               topics.House(house.id, "actuation/#")},
                              topics.House(house.id, "result"), topics.House(house.id, "error"));
      !s.ok()) {
    std::fprintf(stderr, "heatmpc %s: %s\n", kCommand, s.message().c_str());
    return 1;
  }
  auto fail = [&](const std::string& why) {
    std::printf("%s\n", json{{"error", why}}.dump().c_str());
    std::fprintf(stderr, "heatmpc %s: %s\nheatmpc serve's log ends:\n%s\n", kCommand, why.c_str(),
                 Tail(serve_log, 2000).c_str());
    return 1;
  };
  // heatmpc is up when it says online and has published the house's first setpoints.
  bool up = false;
  for (double waited_s = 0.0; !up && waited_s < o.slot_timeout_s && serve.Running();
       waited_s += 0.2) {
    up = link.WaitFor(0.2, [&] {
      auto sp = link.LastLocked(topics.House(house.id, "setpoints"));
      return link.LastLocked(topics.Availability()) == std::optional<std::string>("online") && sp &&
             !sp->empty();
    });
  }
  if (!up)
    return fail(serve.Running() ? "heatmpc did not come online on the broker"
                                : "heatmpc serve exited");
  // A house starts in shadow mode (advisory setpoints); the installer switches it to active.
  link.Publish(topics.House(house.id, "mode/set"), "active");
  const bool active = link.WaitFor(o.slot_timeout_s, [&] {
    return !link.ResultsLocked().empty() || !link.ErrorsLocked().empty();
  });
  {
    auto lock = link.Lock();
    if (!active || link.ResultsLocked().empty() ||
        link.ResultsLocked().back().value("mode", std::string()) != "active") {
      const std::string why = link.ErrorsLocked().empty() ? "mode/set active was not answered"
                                                          : link.ErrorsLocked().front();
      lock.unlock();
      return fail(why);
    }
  }

  // The options of `heatmpc simulate` (its defaults), so its in-process run is the twin.
  ClosedLoopOptions options;
  options.plant.seed = static_cast<uint64_t>(o.seed);
  options.plant.parameter_perturbation = o.perturbation;
  options.plant.internal_min_off_s = 10800.0;
  options.forecast.seed = static_cast<uint64_t>(o.seed) + 1000;
  options.kpis.band_cold_k = house.comfort.band_cold_k;
  options.kpis.band_warm_k = house.comfort.band_warm_k;
  const int64_t fault_s =
      scenario->start_time_s + static_cast<int64_t>(std::llround(o.fault_after_h * 3600.0));
  for (const std::string& room : o.stuck_valves) {
    const int index = house.RoomIndex(room);
    if (index < 0) return UsageError(kCommand, "--stuck-valve: no room '" + room + "'");
    options.plant.stuck_closed_valves.push_back({index, fault_s});
  }
  if (o.ignores_sg_ready && house.actuation.heat_pump != HeatPumpActuation::kSgReady) {
    return UsageError(kCommand, "--ignores-sg-ready needs --heat-pump-profile sg_ready");
  }
  options.plant.ignores_sg_ready = o.ignores_sg_ready;
  MqttDevice device(house, &link, topics, o.slot_timeout_s);
  const auto wall_start = Clock::now();
  StatusOr<ClosedLoopResult> run = RunClosedLoop(house, *scenario, device, options);
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  if (!run.ok()) return fail(run.status().message());
  if (!device.error().empty()) return fail(device.error());
  serve.Stop();

  const Kpis& k = run->kpis;
  const DeviceCounters& c = device.counters();
  const TimingSummary slot = Summarise(c.slot_ms);
  json rooms = json::object();
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    rooms[house.rooms[i].id] = {{"cold_kh", k.discomfort_cold_kh_per_room.at(i)},
                                {"warm_kh", k.discomfort_warm_kh_per_room.at(i)},
                                {"mean_error_k", k.mean_error_k_per_room.at(i)}};
  }
  const json out = {{"heat_pump_profile", HeatPumpActuationName(house.actuation.heat_pump)},
                    {"valve_profile", ValveActuationName(house.actuation.valves)},
                    {"start", FormatTime(scenario->start_time_s)},
                    {"hours", scenario->duration_s() / 3600.0},
                    {"seed", o.seed},
                    {"cost_dkk", k.cost_dkk},
                    {"energy_kwh", k.energy_kwh},
                    {"heat_kwh", k.heat_kwh},
                    {"discomfort_kh", k.discomfort_kh},
                    {"discomfort_cold_kh", k.discomfort_cold_kh},
                    {"discomfort_warm_kh", k.discomfort_warm_kh},
                    {"comfort_band_cold_k", k.band_cold_k},
                    {"comfort_band_warm_k", k.band_warm_k},
                    {"rooms", rooms},
                    {"compressor_starts", k.compressor_starts},
                    {"refused_restarts", k.refused_restarts},
                    {"fallback_steps", k.fallback_steps},
                    {"sources", c.sources},
                    {"applied",
                     {{"slots", c.slots},
                      {"heat_pump_on_slots", c.heat_pump_on_slots},
                      {"valve_open_room_slots", c.valve_open_room_slots}}},
                    {"mqtt",
                     {{"commands_published", link.published()},
                      {"actuation_messages", link.actuation_messages()},
                      {"slot_ms_median", slot.median},
                      {"slot_ms_max", slot.max},
                      {"wall_s", wall_s}}},
                    {"following", FollowingReport(house, o, scenario->start_time_s, fault_s, c)},
                    {"error", nullptr}};
  std::printf("%s\n", out.dump(2).c_str());
  std::fprintf(stderr,
               "via mqtt (%s + %s, %.1f h): cost %.2f DKK, %.2f kWh, discomfort %.2f K h (cold "
               "%.2f, warm %.2f); %d slots in %.1f s\n",
               HeatPumpActuationName(house.actuation.heat_pump),
               ValveActuationName(house.actuation.valves), scenario->duration_s() / 3600.0,
               k.cost_dkk, k.energy_kwh, k.discomfort_kh, k.discomfort_cold_kh,
               k.discomfort_warm_kh, c.slots, wall_s);
  for (const auto& [actuator, alarm] : c.alarms) {
    std::fprintf(stderr, "not following: %s from %s: %s\n", actuator.c_str(),
                 FormatTime(alarm.first_s).c_str(), alarm.reason.c_str());
  }
  return 0;
}

}  // namespace

void AddBenchMqtt(CLI::App* bench, CommandRun* run) {
  auto o = std::make_shared<BenchMqttOptions>();
  CLI::App* c = bench->add_subcommand(
      "mqtt",
      "runs the house end to end through an MQTT broker: heatmpc serve on one side, a device "
      "simulator playing the hardware of one actuation profile on the other; prints cost and "
      "per-room discomfort as JSON");
  c->add_option("--mqtt-host", o->host, "the broker")->capture_default_str();
  c->add_option("--mqtt-port", o->port, "the broker's port")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  c->add_option("--mqtt-prefix", o->prefix, "heatmpc's topic prefix (default heatmpc-bench-<pid>)");
  c->add_option("--house", o->house, "house file (default: the default house)")
      ->check(CLI::ExistingFile);
  c->add_option("--heat-pump-profile", o->heat_pump_profile, "the heat pump's actuation profile")
      ->check(
          CLI::IsMember({"supply_setpoint", "heating_curve_offset", "sg_ready", "enable_relay"}))
      ->capture_default_str();
  c->add_option("--valve-profile", o->valve_profile, "the rooms' actuation profile")
      ->check(CLI::IsMember({"relays", "room_thermostats"}))
      ->capture_default_str();
  c->add_option("--days", o->days, "simulated days (the synthetic winter)")
      ->check(CLI::Range(1, 60))
      ->capture_default_str();
  c->add_option("--hours", o->hours, "simulated hours instead of --days (a short run)")
      ->check(CLI::Range(0.25, 1440.0));
  c->add_option("--seed", o->seed, "plant, weather and forecast seed (as simulate's --seed)")
      ->capture_default_str();
  c->add_option("--perturbation", o->perturbation,
                "plant parameter perturbation (as simulate's --perturbation)")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  c->add_option("--stuck-valve", o->stuck_valves,
                "a room whose valve stays closed from --fault-after-h on, whatever it is told "
                "(repeatable)");
  c->add_option("--fault-after-h", o->fault_after_h, "when the stuck valves stick, h into the run")
      ->check(CLI::Range(0.0, 1440.0))
      ->capture_default_str();
  c->add_flag("--ignores-sg-ready", o->ignores_sg_ready,
              "the pump ignores its SG-Ready relays from the start (runs on its own curve)");
  c->add_option("--slot-timeout-s", o->slot_timeout_s,
                "longest wait for heatmpc's answer to one slot, s")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  c->callback([o, run] { *run = [o] { return RunBenchMqtt(*o); }; });
}

}  // namespace heatmpc::cli
