// The MQTT bridge against a real broker (Debian's mosquitto, started on a free loopback port
// for the test): the actuation topics are published retained, mode/set answers on the result
// topic, grid limits pushed on grid_limits/set are stored (or refused on the error topic
// naming the field) and what is in force is on the retained grid_limits topic, and the
// discovery configs and retained topics of a deleted house, or of a room a
// replaced house no longer has, are removed with empty retained messages.
#include <gtest/gtest.h>
#include <mosquitto.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "server/automation/home_assistant.h"
#include "server/automation/mqtt_bridge.h"
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

int FreePort() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  close(s);
  return ntohs(a.sin_port);
}

// What the broker delivers on '#': the last payload per topic ("" = retained message
// deleted), kept by a subscriber of its own.
class Watcher {
 public:
  explicit Watcher(int port) {
    mosq_ = mosquitto_new(nullptr, true, this);
    mosquitto_message_callback_set(mosq_, [](mosquitto*, void* self, const mosquitto_message* m) {
      auto* w = static_cast<Watcher*>(self);
      std::lock_guard<std::mutex> lock(w->mutex_);
      w->last_[m->topic] =
          std::string(static_cast<const char*>(m->payload), static_cast<size_t>(m->payloadlen));
    });
    mosquitto_connect_callback_set(
        mosq_, [](mosquitto* m, void*, int) { mosquitto_subscribe(m, nullptr, "#", 1); });
    connected_ = mosquitto_connect(mosq_, "127.0.0.1", port, 30) == MOSQ_ERR_SUCCESS;
    if (connected_) mosquitto_loop_start(mosq_);
  }
  ~Watcher() {
    mosquitto_disconnect(mosq_);
    mosquitto_loop_stop(mosq_, true);
    mosquitto_destroy(mosq_);
  }
  bool connected() const { return connected_; }
  std::optional<std::string> Last(const std::string& topic) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = last_.find(topic);
    if (it == last_.end()) return std::nullopt;
    return it->second;
  }
  std::map<std::string, std::string> All() {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_;
  }
  void Publish(const std::string& topic, const std::string& payload, bool retain = false) {
    mosquitto_publish(mosq_, nullptr, topic.c_str(), static_cast<int>(payload.size()),
                      payload.data(), 1, retain);
  }
  // Polls until pred holds; false after 10 s (a broker round trip takes milliseconds).
  template <typename Pred>
  bool WaitFor(Pred pred) {
    for (int i = 0; i < 500; ++i) {
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return pred();
  }

 private:
  mosquitto* mosq_ = nullptr;
  bool connected_ = false;
  std::mutex mutex_;
  std::map<std::string, std::string> last_;
};

class MqttBridgeBroker : public ApiFixture {
 protected:
  void SetUp() override {
    ApiFixture::SetUp();
    mosquitto_lib_init();
    port_ = FreePort();
    const std::string conf = (dir_ / "mosquitto.conf").string();
    std::ofstream(conf) << "listener " << port_ << " 127.0.0.1\nallow_anonymous true\n"
                        << "persistence false\nlog_dest none\nuser " << getpwuid(getuid())->pw_name
                        << "\n";
    broker_pid_ = fork();
    if (broker_pid_ == 0) {
      execlp("mosquitto", "mosquitto", "-c", conf.c_str(), static_cast<char*>(nullptr));
      execl("/usr/sbin/mosquitto", "mosquitto", "-c", conf.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    ASSERT_GT(broker_pid_, 0);
    for (int i = 0; i < 200 && !watcher_; ++i) {
      auto w = std::make_unique<Watcher>(port_);
      if (w->connected()) {
        watcher_ = std::move(w);
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
      }
    }
    ASSERT_TRUE(watcher_) << "mosquitto did not start on port " << port_;
  }
  void TearDown() override {
    bridge_.reset();
    watcher_.reset();
    if (broker_pid_ > 0) {
      kill(broker_pid_, SIGTERM);
      waitpid(broker_pid_, nullptr, 0);
    }
    ApiFixture::TearDown();
  }
  void StartBridge() {
    cli::MqttOptions o;
    o.host = "127.0.0.1";
    o.port = port_;
    o.client_id = "heatmpc-test-" + std::to_string(getpid());
    o.publish_poll_ms = 50;
    bridge_ = std::make_unique<cli::MqttBridge>(service_.get(), nullptr, o, [](int, auto&) {});
    ASSERT_TRUE(bridge_->Start().ok());
  }
  bool Holds(const std::string& topic) {
    auto v = watcher_->Last(topic);
    return v && !v->empty();
  }
  bool Cleared(const std::string& topic) {
    auto v = watcher_->Last(topic);
    return v && v->empty();
  }

  int port_ = 0;
  pid_t broker_pid_ = -1;
  std::unique_ptr<Watcher> watcher_;
  std::unique_ptr<cli::MqttBridge> bridge_;
};

TEST_F(MqttBridgeBroker, ActuationTopicsAndModeSetOverTheBroker) {
  StartBridge();
  const std::string r0 = DefaultHouse().rooms[0].id;
  // Each published by the bridge in its own time: wait for all of them.
  for (const std::string& topic :
       {std::string("heatmpc/default/actuation/heat_pump/enable"),
        std::string("heatmpc/default/actuation/heat_pump/supply_temperature_c"),
        "heatmpc/default/actuation/rooms/" + r0 + "/valve",
        std::string("homeassistant/select/heatmpc_default/mode/config")}) {
    EXPECT_TRUE(watcher_->WaitFor([&] { return Holds(topic); })) << topic;
  }
  watcher_->Publish("heatmpc/default/mode/set", "shadow");
  ASSERT_TRUE(watcher_->WaitFor([&] { return Holds("heatmpc/default/result"); }));
  const auto result = nlohmann::json::parse(*watcher_->Last("heatmpc/default/result"));
  EXPECT_EQ(result["mode"], "shadow");
  EXPECT_EQ(result["topic"], "heatmpc/default/mode/set");
  EXPECT_EQ(Json(Call("GET", "/api/v1/houses/default/mode"))["mode"], "shadow");
  // The select's state (advisory) follows on the retained setpoints.
  EXPECT_TRUE(watcher_->WaitFor([&] {
    auto sp = watcher_->Last("heatmpc/default/setpoints");
    return sp && !sp->empty() && nlohmann::json::parse(*sp)["advisory"] == true;
  }));
}

TEST_F(MqttBridgeBroker, GridLimitsPushedOverTheBroker) {
  using nlohmann::json;
  const std::string h = "/api/v1/houses/default";
  ASSERT_EQ(Call("POST", h + "/measurements", Sample(kT0, 20.0)).status, 200);
  auto lock = [](int64_t from_s, int64_t to_s) {
    return json{{"from", FormatTime(from_s)}, {"to", FormatTime(to_s)}, {"lock", true}};
  };
  // A retained push (replayed by the broker at the bridge's subscription) is never run.
  watcher_->Publish("heatmpc/default/grid_limits/set",
                    json{{"intervals", {lock(kT0 + 900, kT0 + 1800)}}}.dump(), true);
  ASSERT_TRUE(watcher_->WaitFor([&] { return Holds("heatmpc/default/grid_limits/set"); }));
  StartBridge();
  ASSERT_TRUE(watcher_->WaitFor([&] { return Holds("heatmpc/default/error"); }));
  EXPECT_EQ(json::parse(*watcher_->Last("heatmpc/default/error"))["error"]["code"],
            "retained_command");
  EXPECT_TRUE(Json(Call("GET", h + "/grid-limits"))["pushed"].empty());
  auto pushed = [&](const std::string& topic) {
    auto v = watcher_->Last(topic);
    return v && !v->empty() ? json::parse(*v)["pushed"].size() : size_t{99};
  };
  // At start: what is in force (nothing pushed yet) on the retained state topic.
  ASSERT_TRUE(watcher_->WaitFor([&] { return pushed("heatmpc/default/grid_limits") == 0; }));

  // A good push: stored (GET shows it), answered on the result topic, the state follows.
  const json good = {{"intervals", {lock(kT0 + 3600, kT0 + 7200)}}};
  watcher_->Publish("heatmpc/default/grid_limits/set", good.dump());
  ASSERT_TRUE(watcher_->WaitFor([&] { return pushed("heatmpc/default/result") == 1; }));
  const json result = json::parse(*watcher_->Last("heatmpc/default/result"));
  EXPECT_EQ(result["topic"], "heatmpc/default/grid_limits/set");
  const json stored = Json(Call("GET", h + "/grid-limits"));
  ASSERT_EQ(stored["pushed"].size(), 1u);
  EXPECT_EQ(stored["pushed"][0], good["intervals"][0]);
  EXPECT_TRUE(watcher_->WaitFor([&] { return pushed("heatmpc/default/grid_limits") == 1; }));
  EXPECT_EQ(json::parse(*watcher_->Last("heatmpc/default/grid_limits")), stored);

  // Bad pushes: answered on the error topic naming the field; nothing stored.
  json many = json::array();
  for (int k = 0; k < 4; ++k) many.push_back(lock(kT0 + k * 7200, kT0 + k * 7200 + 1800));
  const std::pair<json, std::string> bad[] = {
      {json{{"intervals", {lock(kT0 + 7200, kT0 + 3600)}}}, "/intervals/0/to"},
      {json{{"intervals", many}}, "/intervals/"}};  // more locks a day than max_locks_per_day
  for (const auto& [body, field] : bad) {
    watcher_->Publish("heatmpc/default/error", "");  // forget the last error
    ASSERT_TRUE(watcher_->WaitFor([&] { return watcher_->Last("heatmpc/default/error") == ""; }));
    watcher_->Publish("heatmpc/default/grid_limits/set", body.dump());
    ASSERT_TRUE(watcher_->WaitFor([&] { return Holds("heatmpc/default/error"); })) << body;
    const json error = json::parse(*watcher_->Last("heatmpc/default/error"));
    EXPECT_EQ(error["topic"], "heatmpc/default/grid_limits/set");
    EXPECT_EQ(error["http_status"], 422);
    EXPECT_EQ(error["error"]["field"].get<std::string>().rfind(field, 0), 0u) << error.dump();
    EXPECT_EQ(Json(Call("GET", h + "/grid-limits")), stored) << "nothing stored: " << body;
  }
  EXPECT_EQ(pushed("heatmpc/default/grid_limits"), 1u);
}

TEST_F(MqttBridgeBroker, DeletedHousesAndRoomsLeaveHomeAssistant) {
  HouseConfig two = DefaultHouseFirstRooms(2);
  two.id = "two";
  ASSERT_TRUE(service_->AddHouse(two, HouseToJson(two)).ok());
  StartBridge();
  const std::string room1 = cli::DiscoveryId(two.rooms[1].id);
  const std::string climate1 = "homeassistant/climate/heatmpc_two/" + room1 + "_climate/config";
  const std::string select = "homeassistant/select/heatmpc_two/mode/config";
  ASSERT_TRUE(watcher_->WaitFor([&] { return Holds(climate1) && Holds(select); }));
  ASSERT_TRUE(watcher_->WaitFor(
      [&] { return Holds("heatmpc/two/actuation/rooms/" + two.rooms[1].id + "/valve"); }));

  // The house replaced with one room: the second room's entities and topics go.
  HouseConfig one = DefaultHouseFirstRooms(1);
  one.id = "two";
  std::vector<std::string> notes;
  ASSERT_TRUE(service_->ReplaceHouse(one, HouseToJson(one), &notes).ok());
  // Both go, in whichever order the bridge publishes them (waiting for one and then
  // reading the other at once failed under load).
  const std::string valve1 = "heatmpc/two/actuation/rooms/" + two.rooms[1].id + "/valve";
  EXPECT_TRUE(watcher_->WaitFor([&] { return Cleared(climate1) && Cleared(valve1); }));
  EXPECT_TRUE(Holds("homeassistant/climate/heatmpc_two/" + cli::DiscoveryId(two.rooms[0].id) +
                    "_climate/config"));

  // The house deleted: every config it had and its retained topics are emptied.
  ASSERT_TRUE(service_->DeleteHouse("two").ok());
  auto of_house_two = [](const std::string& topic) {
    return (topic.rfind("homeassistant/", 0) == 0 &&
            topic.find("/heatmpc_two/") != std::string::npos) ||
           topic.rfind("heatmpc/two/", 0) == 0;
  };
  auto all_cleared = [&] {
    for (const auto& [topic, payload] : watcher_->All()) {
      if (of_house_two(topic) && !payload.empty()) return false;
    }
    return true;
  };
  EXPECT_TRUE(watcher_->WaitFor([&] { return Cleared(select) && all_cleared(); }));
  for (const auto& [topic, payload] : watcher_->All()) {
    if (of_house_two(topic)) {
      EXPECT_TRUE(payload.empty()) << topic;
    }
  }
  // The same house again: announced and published anew, though its payloads are those the
  // bridge published before the deletion.
  ASSERT_TRUE(service_->AddHouse(one, HouseToJson(one)).ok());
  const std::string valve0 = "heatmpc/two/actuation/rooms/" + two.rooms[0].id + "/valve";
  EXPECT_TRUE(watcher_->WaitFor(
      [&] { return Holds(select) && Holds("heatmpc/two/setpoints") && Holds(valve0); }));
  // The other house is untouched.
  EXPECT_TRUE(Holds("homeassistant/select/heatmpc_default/mode/config"));
  EXPECT_TRUE(Holds("heatmpc/default/setpoints"));
}

}  // namespace
}  // namespace heatmpc::testing
