// Switching the model version carries the estimator state across (docs/identification.md,
// "Switching versions"): with the production control loop, the step after a switch to an
// identical version gives exactly the setpoints of no switch, and a changed version starts
// from the same estimates (no restart of the filters), so its setpoints differ only by what
// one step of the other model implies.
#include <cmath>

#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

using nlohmann::json;

const std::string kH = "/api/v1/houses/default";

class ModelSwitch : public ApiFixture {
 protected:
  enum class Switch { kNone, kIdentical, kChanged };
  struct Outcome {
    json state_before_step;  // estimates right after the switch (or none), before the step
    json setpoints;          // of the step after it
    json state_after_step;
  };

  void SetUp() override {
    factory_ = service::MakeControlLoopEngineFactory(ControlLoopOptions{});
    configure_ = [](service::ServiceOptions* o) { o->max_samples_per_request = 1000; };
    ApiFixture::SetUp();
  }

  json SampleAt(int64_t t) const {
    json rooms, valves;
    int i = 0;
    for (const RoomConfig& room : DefaultHouse().rooms) {
      rooms[room.id] = 20.5 + 0.1 * i + 0.2 * std::sin(static_cast<double>(t - kT0) / 7200.0);
      valves[room.id] = (i++ % 2) == 0;
    }
    return {{"time", FormatTime(t)},        {"room_temperatures_c", rooms},
            {"outdoor_temperature_c", 1.0}, {"solar_irradiance_w_m2", 0.0},
            {"supply_temperature_c", 28.0}, {"heat_pump_electric_power_w", 700.0},
            {"valves_open", valves}};
  }

  Outcome Run(Switch what) {
    router_.reset();
    service_.reset();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    Open();
    json weather = json::array(), prices = json::array();
    for (int h = 0; h < 72; ++h) {
      const std::string t = FormatTime(kT0 + h * 3600);
      weather.push_back({{"time", t},
                         {"outdoor_temperature_c", 1.0 - 0.1 * (h % 24)},
                         {"solar_irradiance_w_m2", 0.0}});
      prices.push_back({{"time", t}, {"price_dkk_per_kwh", 0.3 + 0.1 * (h % 7)}});
    }
    EXPECT_EQ(Call("PUT", kH + "/forecasts/weather",
                   json{{"issued_at", FormatTime(kT0)}, {"points", weather}}.dump())
                  .status,
              200);
    EXPECT_EQ(Call("PUT", kH + "/forecasts/prices", json{{"points", prices}}.dump()).status, 200);
    json samples = json::array();
    for (int k = 0; k < 12; ++k) samples.push_back(SampleAt(kT0 + k * 900));
    const api::Response posted =
        Call("POST", kH + "/measurements", json{{"samples", samples}}.dump());
    EXPECT_EQ(posted.status, 200) << posted.body;
    if (what != Switch::kNone) {
      HouseConfig house = DefaultHouse();
      if (what == Switch::kChanged) {
        for (RoomConfig& room : house.rooms) room.floor_capacity_j_per_k *= 1.2;
      }
      db::ModelVersionRecord v;
      v.created_at_s = now_s_;
      v.origin = "manual";
      v.description = "test";
      v.house_json = HouseToJson(house);
      EXPECT_TRUE(service_->store()
                      ->houses()
                      .AddModelVersion("default", &v, false, {kT0, "test", ""})
                      .ok());
      std::vector<std::string> notes;
      const Status s = service_->ActivateModelVersion("default", v.version, &notes);
      EXPECT_TRUE(s.ok()) << s.message();
    }
    Outcome out;
    out.state_before_step = Json(Call("GET", kH + "/state"));
    EXPECT_EQ(Call("POST", kH + "/measurements", SampleAt(kT0 + 12 * 900).dump()).status, 200);
    out.setpoints = Json(Call("GET", kH + "/setpoints"));
    out.state_after_step = Json(Call("GET", kH + "/state"));
    return out;
  }
};

TEST_F(ModelSwitch, AnIdenticalVersionGivesExactlyTheSetpointsOfNoSwitch) {
  const Outcome none = Run(Switch::kNone);
  const Outcome same = Run(Switch::kIdentical);
  EXPECT_EQ(same.state_before_step, none.state_before_step);
  for (const char* field : {"heat_pump_on", "supply_temperature_c", "valves_open", "source"}) {
    EXPECT_EQ(same.setpoints[field], none.setpoints[field]) << field;
  }
  EXPECT_EQ(same.state_after_step["rooms"], none.state_after_step["rooms"]);
}

TEST_F(ModelSwitch, AChangedVersionStartsFromTheSameEstimatesAndMovesThemOnlyByOneStep) {
  const Outcome none = Run(Switch::kNone);
  const Outcome changed = Run(Switch::kChanged);
  // The filters carried on: the estimates at the switch are the old model's, bit for bit.
  EXPECT_EQ(changed.state_before_step, none.state_before_step);
  // One 15-minute step of a model with 20 % more floor capacity moves a room estimate by
  // hundredths of a kelvin, not by the restart of a filter.
  for (const auto& [room, e] : none.state_after_step["rooms"].items()) {
    const double a = e["temperature_c"].get<double>();
    const double b = changed.state_after_step["rooms"][room]["temperature_c"].get<double>();
    EXPECT_LT(std::abs(a - b), 0.05) << room;
  }
  // The supply temperature (bounded 20-35 C) moves by less than a fifth of its range.
  EXPECT_LT(std::abs(changed.setpoints["supply_temperature_c"].get<double>() -
                     none.setpoints["supply_temperature_c"].get<double>()),
            3.0);
}

// Issue 25: after a restart or a model switch the setpoints read "rooms": {} and
// "notes": [] until the next step (the dashboard said it had not judged the rooms yet).
// The last step's statuses and notes are stored with it and served again.
TEST_F(ModelSwitch, TheLastStepsRoomStatusesAndNotesSurviveARestartAndAModelSwitch) {
  Run(Switch::kNone);
  // A sample without the outdoor temperature: the step notes the input it left out.
  json sample = SampleAt(kT0 + 13 * 900 + 60 * 60);
  sample.erase("outdoor_temperature_c");
  ASSERT_EQ(Call("POST", kH + "/measurements", sample.dump()).status, 200);
  const json before = Json(Call("GET", kH + "/setpoints"));
  ASSERT_EQ(before["rooms"].size(), DefaultHouse().rooms.size()) << before.dump();
  ASSERT_FALSE(before["notes"].empty()) << before.dump();
  Open();  // a restart
  const json restarted = Json(Call("GET", kH + "/setpoints"));
  EXPECT_EQ(restarted["time"], before["time"]);
  EXPECT_EQ(restarted["rooms"], before["rooms"]);
  EXPECT_EQ(restarted["notes"], before["notes"]);
  db::ModelVersionRecord v;
  v.created_at_s = now_s_;
  v.origin = "manual";
  v.description = "test";
  v.house_json = HouseToJson(DefaultHouse());
  ASSERT_TRUE(
      service_->store()->houses().AddModelVersion("default", &v, false, {kT0, "test", ""}).ok());
  std::vector<std::string> notes;
  ASSERT_TRUE(service_->ActivateModelVersion("default", v.version, &notes).ok());
  const json switched = Json(Call("GET", kH + "/setpoints"));
  EXPECT_EQ(switched["rooms"], before["rooms"]);
  EXPECT_EQ(switched["notes"], before["notes"]);
}

}  // namespace
}  // namespace heatmpc::testing
