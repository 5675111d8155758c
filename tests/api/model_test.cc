// Model versions, fit jobs and shadow mode through the router (docs/identification.md):
// every endpoint, its bad input (the field named, nothing stored), restart safety.
#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <mutex>
#include <thread>

#include "api/http_types.h"
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

using nlohmann::json;

const std::string kH = "/api/v1/houses/default";

class ApiModel : public ApiFixture {
 protected:
  void SetUp() override {
    configure_ = [this](service::ServiceOptions* o) {
      o->max_samples_per_request = 1000;
      o->identify_days = 6;
      o->adopt_accepted_fits = adopt_;
      o->log_info = [this](const std::string& message) {
        std::lock_guard<std::mutex> lock(logged_mutex_);
        logged_info_.push_back(message);
      };
      // A fast stand-in for the fit: the prior with room 0.1's floor capacity scaled, with
      // the verdict the test asks for. The service's own checks of the data still run.
      o->identify = [this](const HouseConfig& prior, const IdentificationData& data,
                           const IdentificationOptions& options) -> StatusOr<IdentificationResult> {
        budget_s_ = options.max_wall_s;
        ++fits_run_;
        if (block_) block_->wait();
        if (wait_for_stop_) {
          // Like Identify: runs until its stop hook says stop (bounded, so a broken hook
          // fails the test instead of hanging it).
          const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
          while (!(options.should_stop && options.should_stop()) &&
                 std::chrono::steady_clock::now() < give_up) {
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
          }
          saw_stop_ = options.should_stop && options.should_stop();
          if (saw_stop_) return Unavailable("cancelled").WithReason("cancelled");
        }
        IdentificationResult r;
        r.house = prior;
        r.house.rooms[0].floor_capacity_j_per_k *= 1.1;
        r.parameters.push_back({"/rooms/0/floor_capacity_j_per_k",
                                prior.rooms[0].floor_capacity_j_per_k,
                                r.house.rooms[0].floor_capacity_j_per_k, 1e5});
        r.source = data.source;
        r.first_time_s = data.samples.front().time_s;
        r.end_time_s = data.samples.back().time_s + 900;
        r.holdout_start_s = r.end_time_s - 3 * 86400;
        r.horizons_h = {1, 6, 24};
        for (const std::string& room : data.room_ids) {
          r.rooms.push_back({room, {0.2, 0.3, 0.4}, {0.1, 0.15, 0.2}, 48});
        }
        r.old_total_rms_k = 0.4;
        r.new_total_rms_k = accept_ ? 0.2 : 0.5;
        r.accepted = accept_;
        r.reason = accept_ ? "mean 24 h-ahead RMS 0.400 -> 0.200 K" : "predicts worse";
        return r;
      };
    };
    ApiFixture::SetUp();
  }

  // days of rich samples from kT0 - 1 h: rooms varying, the heat pump cycling, valves
  // alternating, every input the fit needs.
  void PostDays(double days, int64_t skip_from_s = 0, int64_t skip_to_s = 0,
                bool constant = false) {
    json batch = json::array();
    const int64_t end_s = kT0 + static_cast<int64_t>(days * 86400) + 900;
    for (int64_t t = kT0 - 3600; t <= end_s; t += 900) {
      if (t >= skip_from_s && t < skip_to_s) continue;
      json rooms, valves;
      int i = 0;
      for (const RoomConfig& room : DefaultHouse().rooms) {
        const double phase = 2.0 * M_PI * static_cast<double>(t - kT0) / 86400.0 + i;
        rooms[room.id] = constant ? 21.0 : 21.0 + 0.5 * std::sin(phase);
        valves[room.id] = ((t / 900) + i++) % 3 != 0;
      }
      const bool on = (t / 3600) % 2 == 0;
      batch.push_back({{"time", FormatTime(t)},
                       {"room_temperatures_c", rooms},
                       {"outdoor_temperature_c", 2.0},
                       {"solar_irradiance_w_m2", 0.0},
                       {"supply_temperature_c", on ? 30.0 : 22.0},
                       {"heat_pump_electric_power_w", on ? 800.0 : 0.0},
                       {"valves_open", valves}});
      if (batch.size() == 96) Flush(&batch);
    }
    Flush(&batch);
  }
  void Flush(json* batch) {
    if (batch->empty()) return;
    const api::Response r = Call("POST", kH + "/measurements", json{{"samples", *batch}}.dump());
    ASSERT_EQ(r.status, 200) << r.body;
    *batch = json::array();
  }
  std::string Window(int64_t from_s, int64_t to_s) {
    return json{{"from", FormatTime(from_s)}, {"to", FormatTime(to_s)}}.dump();
  }
  json Versions() { return Json(Call("GET", kH + "/model/versions")); }
  size_t Jobs() { return Json(Call("GET", kH + "/model/fits"))["jobs"].size(); }
  void ExpectInvalid(const std::string& body, const std::string& field, const std::string& why) {
    const api::Response r = Call("POST", kH + "/model/fits", body);
    EXPECT_EQ(r.status, 422) << why << ": " << r.body;
    EXPECT_EQ(Json(r)["error"]["field"], field) << why << ": " << r.body;
    EXPECT_EQ(Jobs(), 0u) << why << ": no job stored";
    EXPECT_EQ(Versions()["versions"].size(), 1u) << why << ": no version stored";
  }

  bool accept_ = true;
  bool adopt_ = false;
  std::shared_future<void>* block_ = nullptr;
  std::atomic<int> fits_run_{0};
  std::atomic<bool> wait_for_stop_{false}, saw_stop_{false};
  std::atomic<double> budget_s_{-1.0};
  std::mutex logged_mutex_;
  std::vector<std::string> logged_info_;  // ServiceOptions::log_info, from any thread
  // The lines logged so far, for a message naming what is missing.
  std::string LoggedInfo() {
    std::lock_guard<std::mutex> lock(logged_mutex_);
    std::string all;
    for (const std::string& line : logged_info_) all += line + "\n";
    return all;
  }
};

TEST_F(ApiModel, ANewHouseHasVersionOneAndStartsInShadowModeWithAdvisorySetpoints) {
  const json v = Versions();
  EXPECT_EQ(v["active_version"], 1);
  EXPECT_EQ(v["mode"], "shadow");
  ASSERT_EQ(v["versions"].size(), 1u);
  EXPECT_EQ(v["versions"][0]["origin"], "house_file");
  EXPECT_TRUE(v["versions"][0]["active"].get<bool>());
  PostDays(0.1);
  EXPECT_TRUE(Json(Call("GET", kH + "/setpoints"))["advisory"].get<bool>());
  api::Response r = Call("PUT", kH + "/mode", R"({"mode":"active"})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(r)["mode"], "active");
  EXPECT_FALSE(Json(Call("GET", kH + "/setpoints"))["advisory"].get<bool>());
  Open();  // the mode survives a restart
  EXPECT_EQ(Json(Call("GET", kH + "/mode"))["mode"], "active");
  EXPECT_FALSE(Json(Call("GET", kH + "/setpoints"))["advisory"].get<bool>());
}

TEST_F(ApiModel, BadModeIsRefusedNamingTheFieldAndChangesNothing) {
  for (const char* body : {R"({"mode":"bogus"})", R"({"mode":1})", R"({})", R"([])"}) {
    const api::Response r = Call("PUT", kH + "/mode", body);
    EXPECT_EQ(r.status, 422) << body;
    EXPECT_EQ(Json(r)["error"]["field"], "/mode") << body;
  }
  EXPECT_EQ(Json(Call("GET", kH + "/mode"))["mode"], "shadow");
  EXPECT_EQ(Call("PUT", kH + "/mode", R"({"mode":"active"})", false).status, 401);
  EXPECT_EQ(Call("GET", "/api/v1/houses/nope/mode").status, 404);
}

TEST_F(ApiModel, AFitRunsAsAJobStoresAVersionAndActivatingItCarriesAcrossARestart) {
  PostDays(6);
  const api::Response started = Call("POST", kH + "/model/fits", Window(kT0, kT0 + 6 * 86400));
  ASSERT_EQ(started.status, 202) << started.body;
  const json job = Json(started);
  EXPECT_EQ(started.headers.at("Location"),
            kH + "/model/fits/" + std::to_string(job["id"].get<int>()));
  EXPECT_TRUE(job["state"] == "queued" || job["state"] == "running") << job;
  service_->WaitForFits();
  const json done = Json(Call("GET", kH + "/model/fits/" + std::to_string(job["id"].get<int>())));
  EXPECT_EQ(done["state"], "done") << done;
  EXPECT_EQ(done["version"], 2);
  EXPECT_EQ(done["accepted"], true);
  EXPECT_EQ(done["from"], FormatTime(kT0));
  // Stored, not yet active (adoption is the user's unless configured).
  json versions = Versions();
  EXPECT_EQ(versions["active_version"], 1);
  ASSERT_EQ(versions["versions"].size(), 2u);
  EXPECT_EQ(versions["versions"][1]["origin"], "fit");
  const json v2 = Json(Call("GET", kH + "/model/versions/2"));
  EXPECT_EQ(v2["report"]["parameters"][0]["path"], "/rooms/0/floor_capacity_j_per_k");
  EXPECT_EQ(v2["report"]["rooms"].size(), DefaultHouse().rooms.size());
  const double fitted = v2["house"]["rooms"][0]["floor_capacity_j_per_k"].get<double>();
  EXPECT_DOUBLE_EQ(fitted, DefaultHouse().rooms[0].floor_capacity_j_per_k * 1.1);

  const api::Response activated = Call("PUT", kH + "/model/active", R"({"version":2})");
  ASSERT_EQ(activated.status, 200) << activated.body;
  EXPECT_EQ(Json(activated)["active_version"], 2);
  EXPECT_DOUBLE_EQ(Json(Call("GET", kH))["rooms"][0]["floor_capacity_j_per_k"].get<double>(),
                   fitted)
      << "the house runs with the fitted parameters";
  Open();  // restart
  EXPECT_EQ(Versions()["active_version"], 2);
  EXPECT_DOUBLE_EQ(Json(Call("GET", kH))["rooms"][0]["floor_capacity_j_per_k"].get<double>(),
                   fitted);
  // Rollback.
  ASSERT_EQ(Call("PUT", kH + "/model/active", R"({"version":1})").status, 200);
  EXPECT_DOUBLE_EQ(Json(Call("GET", kH))["rooms"][0]["floor_capacity_j_per_k"].get<double>(),
                   DefaultHouse().rooms[0].floor_capacity_j_per_k);
  const json history = Versions();
  EXPECT_EQ(history["active_version"], 1);
  EXPECT_EQ(history["versions"].size(), 2u) << "activation adds no version";
  auto events = service_->store()->steps().Events("default", "model_activated", 0, INT64_MAX);
  ASSERT_TRUE(events.ok());
  EXPECT_EQ(events->size(), 2u) << "each switch is in the history";
}

TEST_F(ApiModel, ARejectedFitIsStoredAsRejectedAndChangesNothingThatRuns) {
  accept_ = false;
  PostDays(6);
  ASSERT_EQ(Call("POST", kH + "/model/fits", "").status, 202) << "default window";
  service_->WaitForFits();
  const json jobs = Json(Call("GET", kH + "/model/fits"))["jobs"];
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0]["state"], "done");
  EXPECT_EQ(jobs[0]["accepted"], false);
  EXPECT_NE(jobs[0]["reason"].get<std::string>().find("rejected: predicts worse"),
            std::string::npos);
  const json v = Versions();
  EXPECT_EQ(v["active_version"], 1);
  EXPECT_FALSE(v["versions"][1]["accepted"].get<bool>());
  EXPECT_DOUBLE_EQ(Json(Call("GET", kH))["rooms"][0]["floor_capacity_j_per_k"].get<double>(),
                   DefaultHouse().rooms[0].floor_capacity_j_per_k);
}

TEST_F(ApiModel, AnAcceptedFitIsAdoptedAndTheHouseLeavesShadowModeWhenConfigured) {
  adopt_ = true;
  Open();
  PostDays(6);
  ASSERT_EQ(Call("POST", kH + "/model/fits", "{}").status, 202);
  service_->WaitForFits();
  const json v = Versions();
  EXPECT_EQ(v["active_version"], 2);
  EXPECT_EQ(v["mode"], "active");
  EXPECT_FALSE(Json(Call("GET", kH + "/setpoints"))["advisory"].get<bool>());
}

TEST_F(ApiModel, BadWindowsAndPoorDataAreRefusedNamingTheFieldAndStoreNothing) {
  ExpectInvalid(Window(kT0, kT0 + 6 * 86400), "/from", "no samples at all");
  PostDays(6, kT0 + 2 * 86400, kT0 + 2 * 86400 + 7200);  // a 2 h gap on day 3
  ExpectInvalid(Window(kT0, kT0 + 86400), "/from", "too short");
  ExpectInvalid(Window(kT0 + 86400, kT0), "/to", "reversed");
  ExpectInvalid(Window(kT0, kT0 + 30 * 86400), "/to", "in the future");
  ExpectInvalid(Window(kT0, kT0 + 6 * 86400), "/from", "a gap");
  ExpectInvalid(R"({"from":"yesterday"})", "/from", "not a time");
  ExpectInvalid(R"({"from":5})", "/from", "not a string");
  ExpectInvalid(R"({"window":1})", "/window", "unknown field");
  EXPECT_EQ(fits_run_, 0);
}

// Issue 25: a new house with one day of data and the default window (from 6 days before
// its newest sample) was told about "a gap" instead of that its history is too short.
TEST_F(ApiModel, ADefaultWindowOnTooShortAHistorySaysHowMuchThereIsAndHowMuchAFitNeeds) {
  PostDays(1);
  const api::Response r = Call("POST", kH + "/model/fits", "{}");
  EXPECT_EQ(r.status, 422) << r.body;
  const json error = Json(r)["error"];
  EXPECT_EQ(error["code"], "history_too_short") << r.body;
  EXPECT_EQ(error["field"], "/from") << r.body;
  const std::string message = error["message"];
  EXPECT_EQ(message.find("gap"), std::string::npos) << message;
  EXPECT_NE(message.find("25 h of samples"), std::string::npos) << message;
  EXPECT_NE(message.find("at least 120 h"), std::string::npos) << message;
  EXPECT_EQ(Jobs(), 0u);
  // Enough history, but a window reaching back before it: named, with the first sample.
  PostDays(6);
  const api::Response early =
      Call("POST", kH + "/model/fits", Window(kT0 - 86400, kT0 + 6 * 86400));
  EXPECT_EQ(early.status, 422) << early.body;
  EXPECT_EQ(Json(early)["error"]["code"], "window_before_history") << early.body;
  EXPECT_NE(Json(early)["error"]["message"].get<std::string>().find(FormatTime(kT0 - 3600)),
            std::string::npos)
      << early.body;
  EXPECT_EQ(Jobs(), 0u);
  EXPECT_EQ(fits_run_, 0);
}

// Issue 25: a POST without a body (Content-Length 0, often no Content-Type either) to an
// endpoint whose fields are all optional is the empty object; one that needs fields says
// the body is empty.
TEST_F(ApiModel, AnEmptyBodyIsTheEmptyObjectWhereEveryFieldIsOptional) {
  PostDays(6);
  for (const std::string type : {"", "application/json"}) {
    const api::Response fit = Call("POST", kH + "/model/fits", "", true, type);
    EXPECT_EQ(fit.status, 202) << "content type '" << type << "': " << fit.body;
    service_->WaitForFits();
  }
  EXPECT_EQ(Jobs(), 2u);
  const api::Response excitation = Call("POST", kH + "/model/excitation", "", true, "");
  EXPECT_EQ(excitation.status, 400) << excitation.body;
  EXPECT_EQ(Json(excitation)["error"]["code"], "empty_body") << excitation.body;
  EXPECT_NE(Json(excitation)["error"]["message"].get<std::string>().find("empty"),
            std::string::npos)
      << excitation.body;
  const api::Response mode = Call("PUT", kH + "/mode", "", true, "");
  EXPECT_EQ(mode.status, 400) << mode.body;
  EXPECT_EQ(Json(mode)["error"]["code"], "empty_body") << mode.body;
  // A body that is there still needs the JSON content type.
  EXPECT_EQ(Call("POST", kH + "/model/fits", "{}", true, "text/plain").status, 415);
}

// Issue 25: the server's log said nothing when houses came and went, fits ran, versions
// switched or the mode changed. One info line each, with the house and what changed.
TEST_F(ApiModel, HouseFitVersionAndModeChangesAreLoggedWithTheHouseAndWhatChanged) {
  PostDays(6);
  ASSERT_EQ(Call("POST", kH + "/model/fits", Window(kT0, kT0 + 6 * 86400)).status, 202);
  service_->WaitForFits();
  ASSERT_EQ(Call("PUT", kH + "/model/active", R"({"version":2})").status, 200);
  ASSERT_EQ(Call("PUT", kH + "/mode", R"({"mode":"active"})").status, 200);
  json file = json::parse(HouseToJson(DefaultHouse()));
  file["id"] = "annex";
  ASSERT_EQ(Call("POST", "/api/v1/houses", file.dump()).status, 201);
  ASSERT_EQ(Call("DELETE", "/api/v1/houses/annex").status, 204);
  const std::string log = LoggedInfo();
  for (const std::string line :
       {"house 'default': fit job 1 queued (2021-01-04T00:00:00Z .. 2021-01-10T00:00:00Z, "
        "requested by api)",
        "house 'default': fit job 1 started (2021-01-04T00:00:00Z .. 2021-01-10T00:00:00Z)",
        "house 'default': fit job 1 done (model version 2): accepted",
        "house 'default': model version 2 (fit) activated, replacing version 1",
        "house 'default': mode shadow -> active", "house 'annex' created (11 rooms, shadow mode)",
        "house 'annex' deleted"}) {
    EXPECT_NE(log.find(line), std::string::npos) << "missing: " << line << "\nlogged:\n" << log;
  }
}

TEST_F(ApiModel, ConstantDataIsRefusedAsNotExciting) {
  PostDays(6, 0, 0, true);
  const api::Response r = Call("POST", kH + "/model/fits", Window(kT0, kT0 + 6 * 86400));
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_EQ(Json(r)["error"]["code"], "data_not_enough") << r.body;
  EXPECT_EQ(Jobs(), 0u);
}

TEST_F(ApiModel, BadVersionChoicesAreRefusedNamingTheField) {
  for (const char* body : {R"({"version":"2"})", R"({"version":0})", R"({"version":1.5})",
                           R"({"version":99})", R"({})"}) {
    const api::Response r = Call("PUT", kH + "/model/active", body);
    EXPECT_EQ(r.status, 422) << body << " " << r.body;
    EXPECT_EQ(Json(r)["error"]["field"], "/version") << body;
  }
  EXPECT_EQ(Versions()["active_version"], 1);
  EXPECT_EQ(Call("GET", kH + "/model/versions/7").status, 404);
  EXPECT_EQ(Call("GET", kH + "/model/versions/x").status, 404);
  EXPECT_EQ(Call("GET", kH + "/model/fits/3").status, 404);
  EXPECT_EQ(Call("DELETE", kH + "/model/fits/3").status, 404);
}

TEST_F(ApiModel, ACancelledRunningFitStopsAtOnceStoresNoVersionAndOneFitPerHouseAtATime) {
  PostDays(6);
  wait_for_stop_ = true;  // the fit runs until its stop hook fires
  const json before = Versions();
  const json job = Json(Call("POST", kH + "/model/fits", "{}"));
  const std::string path = kH + "/model/fits/" + std::to_string(job["id"].get<int>());
  while (fits_run_ == 0) std::this_thread::yield();  // the fit is running
  const api::Response again = Call("POST", kH + "/model/fits", "{}");
  EXPECT_EQ(again.status, 409);
  EXPECT_EQ(Json(again)["error"]["code"], "fit_in_progress");
  const api::Response cancel = Call("DELETE", path);
  EXPECT_EQ(cancel.status, 200) << cancel.body;
  // The DELETE stopped the running fit (its should_stop) and answers with the end state.
  EXPECT_TRUE(saw_stop_) << "the fit's stop hook never said stop";
  EXPECT_EQ(Json(cancel)["state"], "cancelled") << cancel.body;
  service_->WaitForFits();
  const json after = Json(Call("GET", path));
  EXPECT_EQ(after["state"], "cancelled") << after;
  EXPECT_TRUE(after["version"].is_null());
  const json models = Versions();
  EXPECT_EQ(models["versions"].size(), 1u);
  EXPECT_EQ(models["active_version"], before["active_version"]);
  EXPECT_EQ(models["mode"], before["mode"]);
  EXPECT_EQ(Call("DELETE", path).status, 409) << "already ended";
}

TEST_F(ApiModel, StoppingTheServerStopsARunningFitInsteadOfWaitingForIt) {
  PostDays(6);
  wait_for_stop_ = true;
  const json job = Json(Call("POST", kH + "/model/fits", "{}"));
  while (fits_run_ == 0) std::this_thread::yield();
  Open();  // the service is destroyed (its fit stopped) and opened again on the same store
  EXPECT_TRUE(saw_stop_) << "shutting down waited for the fit instead of stopping it";
  const json after = Json(Call("GET", kH + "/model/fits/" + std::to_string(job["id"].get<int>())));
  EXPECT_EQ(after["state"], "failed") << after;
  EXPECT_NE(after["reason"].get<std::string>().find("interrupted"), std::string::npos) << after;
  EXPECT_TRUE(after["version"].is_null());
  EXPECT_EQ(Versions()["versions"].size(), 1u);
}

TEST_F(ApiModel, AFitGetsTheServersTimeBudgetOrLessWhenAskedAndBadBudgetsAreRefused) {
  PostDays(6);
  ASSERT_EQ(Call("POST", kH + "/model/fits", "{}").status, 202);
  service_->WaitForFits();
  EXPECT_EQ(budget_s_, 900.0) << "the server's --identify-time-budget-s default";
  ASSERT_EQ(Call("POST", kH + "/model/fits", R"({"time_budget_s": 30})").status, 202);
  service_->WaitForFits();
  EXPECT_EQ(budget_s_, 30.0);
  const size_t jobs = Jobs();
  for (const char* bad : {R"({"time_budget_s": "60"})", R"({"time_budget_s": 0})",
                          R"({"time_budget_s": -5})", R"({"time_budget_s": 901})"}) {
    const api::Response r = Call("POST", kH + "/model/fits", bad);
    EXPECT_EQ(r.status, 422) << bad << ": " << r.body;
    EXPECT_EQ(Json(r)["error"]["field"], "/time_budget_s") << bad << ": " << r.body;
  }
  EXPECT_EQ(Jobs(), jobs) << "a refused budget stored a job";
}

TEST_F(ApiModel, AJobLeftRunningByACrashIsMarkedFailedAtStart) {
  db::FitJobRecord job;
  job.house_id = "default";
  job.state = "running";
  job.requested_by = "api";
  job.from_s = kT0;
  job.to_s = kT0 + 86400;
  ASSERT_TRUE(service_->store()->houses().AddFitJob(&job).ok());
  Open();
  const json after = Json(Call("GET", kH + "/model/fits/" + std::to_string(job.id)));
  EXPECT_EQ(after["state"], "failed");
  EXPECT_NE(after["reason"].get<std::string>().find("interrupted"), std::string::npos);
  EXPECT_EQ(Versions()["versions"].size(), 1u);
}

TEST_F(ApiModel, TheNightlyRunFitsHousesWithEnoughDataOnceForNewData) {
  std::vector<std::string> lines = service_->RunNightlyFits();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("skipped"), std::string::npos) << lines[0];
  PostDays(6);
  lines = service_->RunNightlyFits();
  EXPECT_NE(lines[0].find("queued"), std::string::npos) << lines[0];
  service_->WaitForFits();
  lines = service_->RunNightlyFits();
  EXPECT_NE(lines[0].find("no new samples"), std::string::npos) << lines[0];
  EXPECT_EQ(Json(Call("GET", kH + "/model/fits"))["jobs"][0]["requested_by"], "nightly");
}

TEST_F(ApiModel, APutHouseFileIsANewActiveVersion) {
  json file = json::parse(HouseToJson(DefaultHouse()));
  file["rooms"][1]["floor_capacity_j_per_k"] = 1.5e7;
  ASSERT_EQ(Call("PUT", kH, file.dump()).status, 200);
  const json v = Versions();
  EXPECT_EQ(v["active_version"], 2);
  EXPECT_EQ(v["versions"][1]["origin"], "house_file");
}

TEST_F(ApiModel, AnExcitationDayRequestIsStoredAndScheduledUntilItsStart) {
  PostDays(0.1);
  EXPECT_TRUE(Json(Call("GET", kH + "/model/excitation"))["start"].is_null());
  for (const char* body : {R"({})", R"({"start":"soon"})", R"({"start":"2020-01-01T00:00:00Z"})"}) {
    const api::Response r = Call("POST", kH + "/model/excitation", body);
    EXPECT_EQ(r.status, 422) << body;
    EXPECT_EQ(Json(r)["error"]["field"], "/start") << body;
  }
  EXPECT_TRUE(Json(Call("GET", kH + "/model/excitation"))["start"].is_null()) << "nothing stored";
  const std::string start = FormatTime(kT0 + 86400);
  const api::Response r = Call("POST", kH + "/model/excitation", json{{"start", start}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_FALSE(Json(r)["acting"].get<bool>());
  EXPECT_EQ(Json(r)["state"], "scheduled");
  Open();
  EXPECT_EQ(Json(Call("GET", kH + "/model/excitation"))["start"], start);
}

class ApiSketch : public ApiFixture {};

TEST_F(ApiSketch, ANewHouseFromRoomsAreasAdjacencyAndHeatPumpLimitsStartsInShadowMode) {
  // The fixture's router has no reference house: a sketch is refused, nothing stored.
  const json sketch = json::parse(R"({"id": "cottage", "name": "Cottage", "sketch": {
      "rooms": [{"id": "k", "name": "Kitchen", "floor_area_m2": 20},
                {"id": "l", "name": "Living", "floor_area_m2": 40}],
      "adjacent": [["k", "l"]], "heat_pump": {"electric_power_max_w": 1200}}})");
  api::Response r = Call("POST", "/api/v1/houses", sketch.dump());
  EXPECT_EQ(r.status, 422);
  EXPECT_EQ(Json(r)["error"]["field"], "/sketch");
  api::ApiOptions options;
  options.write_token = "secret";
  options.sketch_reference = std::make_shared<const HouseConfig>(DefaultHouse());
  router_ = api::BuildRouter(service_.get(), options);
  for (const auto& [body, field] : std::vector<std::pair<json, std::string>>{
           {json::parse(R"({"id":"c","sketch":{"rooms":[]}})"), "/sketch/rooms"},
           {json::parse(R"({"id":"c","sketch":{"rooms":[{"id":"a","floor_area_m2":0}]}})"),
            "/sketch/rooms/0/floor_area_m2"},
           {json::parse(R"({"id":"c","sketch":{"rooms":[{"id":"a","floor_area_m2":"big"}]}})"),
            "/sketch/rooms/0/floor_area_m2"},
           {json::parse(R"({"id":"c","sketch":{"rooms":[{"id":"a","floor_area_m2":9}],
                            "adjacent":[["a","z"]]}})"),
            "/sketch/adjacent/0/1"},
           {json::parse(R"({"id":"c","sketch":{"rooms":[{"id":"a","floor_area_m2":9}],
                            "heat_pump":{"electric_power_max_w":-5}}})"),
            "/sketch/heat_pump/electric_power_max_w"},
           {json::parse(R"({"id":"c","sketch":{"rooms":[{"id":"a","floor_area_m2":9}],
                            "heat_pump":{"colour":1}}})"),
            "/sketch/heat_pump/colour"}}) {
    r = Call("POST", "/api/v1/houses", body.dump());
    EXPECT_EQ(r.status, 422) << body.dump() << " " << r.body;
    EXPECT_EQ(Json(r)["error"]["field"], field) << body.dump() << " " << r.body;
  }
  EXPECT_EQ(Json(Call("GET", "/api/v1/houses")).size(), 1u) << "nothing stored";
  r = Call("POST", "/api/v1/houses", sketch.dump());
  ASSERT_EQ(r.status, 201) << r.body;
  const json house = Json(Call("GET", "/api/v1/houses/cottage"));
  ASSERT_EQ(house["rooms"].size(), 2u);
  // Per area: the living room (twice the kitchen's area) gets twice its capacities.
  EXPECT_DOUBLE_EQ(house["rooms"][1]["floor_capacity_j_per_k"].get<double>(),
                   2.0 * house["rooms"][0]["floor_capacity_j_per_k"].get<double>());
  const HouseConfig& d = DefaultHouse();
  double c_f = 0.0;
  for (const RoomConfig& room : d.rooms) c_f += room.floor_capacity_j_per_k;
  EXPECT_NEAR(house["rooms"][0]["floor_capacity_j_per_k"].get<double>(),
              c_f / d.TotalFloorAreaM2() * 20.0, 1e-6 * c_f);
  EXPECT_EQ(house["inner_walls"].size(), 1u);
  EXPECT_EQ(house["heat_pump"]["electric_power_max_w"], 1200.0);
  EXPECT_EQ(Json(Call("GET", "/api/v1/houses/cottage/mode"))["mode"], "shadow");
}

}  // namespace
}  // namespace heatmpc::testing
