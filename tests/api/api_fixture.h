#pragma once
// A Service with the default house, a fake engine, a fixed clock and a file database in a
// temporary folder, and a Router; Call() sends one request through the router.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "api/routes.h"
#include "core/common/time.h"
#include "core/io/house_file.h"
#include "tests/support/fake_control_engine.h"
#include "tests/support/test_house.h"

namespace heatmpc::testing {

class ApiFixture : public ::testing::Test {
 protected:
  static constexpr int64_t kNowS = 1700000000;  // the injected wall clock
  static constexpr int64_t kT0 = 1609718400;    // 2021-01-04T00:00:00Z

  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("heatmpc_api_test_" + std::to_string(getpid()) + "_" + std::to_string(counter_++));
    std::filesystem::create_directories(dir_);
    Open();
  }
  void TearDown() override {
    router_.reset();
    service_.reset();
    std::filesystem::remove_all(dir_);
  }
  void Open() {
    router_.reset();
    service_.reset();
    service::ServiceOptions options;
    api::ApiOptions api_options;
    api_options.write_token = "secret";
    api_options.read_token = read_token_;
    options.max_samples_per_request = 5;
    api_options.max_body_bytes = 64 * 1024;
    api_options.web_static_dir = (dir_ / "web").string();
    options.now_s = [this] { return now_s_; };
    options.accept_past_data = accept_past_data_;
    options.retention_s = retention_s_;
    options.step_workers = step_workers_;
    options.max_queued_steps = max_queued_steps_;
    options.log_error = [this](const std::string& message) { logged_errors_.push_back(message); };
    if (configure_) configure_(&options);
    db::StoreOptions store_options;
    store_options.max_page_count = max_page_count_;
    auto store = db::Store::Open((dir_ / "db.sqlite").string(), store_options);
    ASSERT_TRUE(store.ok()) << store.status().message();
    service_ = std::make_unique<service::Service>(options, std::move(store).value(),
                                                  factory_ ? factory_ : FakeControlEngineFactory());
    ASSERT_TRUE(service_->LoadStoredHouses().ok());
    const HouseConfig& house = DefaultHouse();
    ASSERT_TRUE(service_->AddHouse(house, HouseToJson(house)).ok());
    router_ = api::BuildRouter(service_.get(), api_options);
  }
  api::Response Call(const std::string& method, const std::string& path,
                     const std::string& body = "", bool token = true,
                     const std::string& type = "application/json") {
    api::Request r;
    r.method = method;
    const size_t q = path.find('?');
    r.path = path.substr(0, q);
    if (q != std::string::npos) {
      std::string query = path.substr(q + 1);
      size_t start = 0;
      while (start < query.size()) {
        size_t end = query.find('&', start);
        if (end == std::string::npos) end = query.size();
        const std::string pair = query.substr(start, end - start);
        const size_t eq = pair.find('=');
        r.query[pair.substr(0, eq)] = eq == std::string::npos ? "" : pair.substr(eq + 1);
        start = end + 1;
      }
    }
    r.body = body;
    if (!body.empty() || method == "POST" || method == "PUT") r.headers["content-type"] = type;
    if (token) r.headers["authorization"] = "Bearer secret";
    return router_->Handle(r);
  }
  static nlohmann::json Json(const api::Response& r) { return nlohmann::json::parse(r.body); }
  static std::string Sample(int64_t t, double room_c) {
    nlohmann::json rooms;
    for (const RoomConfig& room : DefaultHouse().rooms) rooms[room.id] = room_c;
    return nlohmann::json{{"time", FormatTime(t)},
                          {"room_temperatures_c", rooms},
                          {"heat_pump_electric_power_w", 1000.0}}
        .dump();
  }

  std::filesystem::path dir_;
  std::string read_token_;
  bool accept_past_data_ = true;      // the fixtures post 2021 data at a 2023 wall clock
  int64_t now_s_ = kNowS;             // the injected wall clock; tests may move it
  int64_t retention_s_ = 30 * 86400;  // ServiceOptions::retention_s
  int64_t max_page_count_ = 0;        // StoreOptions::max_page_count (0: no limit)
  int step_workers_ = 2;
  int max_queued_steps_ = 16;
  std::vector<std::string> logged_errors_;  // what the service reported through log_error
  // Applied to the service options before each Open (tests set fits, modes, limits).
  std::function<void(service::ServiceOptions*)> configure_;
  // The control engine (default: the fake one).
  service::ControlEngineFactory factory_;
  std::unique_ptr<service::Service> service_;
  std::unique_ptr<api::Router> router_;
  static inline int counter_ = 0;
};

}  // namespace heatmpc::testing
