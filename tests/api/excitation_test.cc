// The excitation day through the router (docs/identification.md): a requested day marks the
// setpoints and drives the valves by its schedule, DELETE ends it at once, a restart mid-day
// carries on, and the day's edges are events.
#include "core/control/excitation_schedule.h"
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

using nlohmann::json;

const std::string kH = "/api/v1/houses/default";

class ApiExcitation : public ApiFixture {
 protected:
  void SetUp() override {
    // The real loop without the MPC layers: outside the day its setpoints are the
    // rule-based fallback's (rooms at their reference: every valve closed), so the day's
    // valves are told apart from them.
    ControlLoopOptions options;
    options.use_mpc = false;
    factory_ = service::MakeControlLoopEngineFactory(options);
    configure_ = [](service::ServiceOptions* o) { o->max_samples_per_request = 1000; };
    ApiFixture::SetUp();
  }
  // Samples every 15 min in [from_s, to_s], rooms at the default reference, one post each
  // as a house sends them (each step then sees its own slot's sample).
  void PostSamples(int64_t from_s, int64_t to_s) {
    for (int64_t t = from_s; t <= to_s; t += 900) {
      const json batch = json::array({json::parse(Sample(t, 21.0))});
      const api::Response r = Call("POST", kH + "/measurements", json{{"samples", batch}}.dump());
      ASSERT_EQ(r.status, 200) << r.body;
    }
  }
  json Setpoints() { return Json(Call("GET", kH + "/setpoints")); }
  std::vector<bool> ValvesOf(const json& setpoints) {
    std::vector<bool> open;
    for (const RoomConfig& room : DefaultHouse().rooms) {
      open.push_back(setpoints["valves_open"][room.id].get<bool>());
    }
    return open;
  }
  size_t Events(const std::string& kind) {
    auto events = service_->store()->steps().Events("default", kind, 0, kT0 + 30 * 86400);
    EXPECT_TRUE(events.ok());
    return events.ok() ? events->size() : 0;
  }
  ExcitationSchedule Day(int64_t start_s) {
    return ExcitationSchedule(DefaultHouse().id, static_cast<int>(DefaultHouse().rooms.size()),
                              start_s, 900);
  }
};

TEST_F(ApiExcitation, BadStartsAreRefusedNamingStartAndStoreNothing) {
  PostSamples(kT0, kT0);
  for (const std::string& body :
       {std::string(R"({})"), std::string(R"({"start":"soon"})"),
        json{{"start", FormatTime(kT0 - 1800)}}.dump(),  // more than a slot in the past
        json{{"start", FormatTime(kT0 + 15 * 86400)}}.dump()}) {
    const api::Response r = Call("POST", kH + "/model/excitation", body);
    EXPECT_EQ(r.status, 422) << body;
    EXPECT_EQ(Json(r)["error"]["field"], "/start") << body;
  }
  const json got = Json(Call("GET", kH + "/model/excitation"));
  EXPECT_TRUE(got["start"].is_null());
  EXPECT_EQ(got["state"], "none");
  EXPECT_EQ(Events("excitation_requested"), 0u);
  // Within a slot of the clock is fine: the day starts at that slot.
  EXPECT_EQ(
      Call("POST", kH + "/model/excitation", json{{"start", FormatTime(kT0 - 600)}}.dump()).status,
      200);
  EXPECT_EQ(Call("DELETE", kH + "/model/excitation").status, 200);
  EXPECT_EQ(Call("DELETE", kH + "/model/excitation").status, 404) << "nothing left to cancel";
}

TEST_F(ApiExcitation, ARequestedDayMarksSetpointsDrivesTheValvesSurvivesARestartAndEndsOnDelete) {
  PostSamples(kT0, kT0);
  const int64_t start_s = kT0 + 3600;
  const api::Response posted =
      Call("POST", kH + "/model/excitation", json{{"start", FormatTime(start_s)}}.dump());
  ASSERT_EQ(posted.status, 200) << posted.body;
  EXPECT_EQ(Json(posted)["state"], "scheduled");
  EXPECT_FALSE(Json(posted)["acting"].get<bool>());

  // Before the day: the usual setpoints, unmarked.
  PostSamples(kT0 + 900, start_s - 900);
  json sp = Setpoints();
  EXPECT_FALSE(sp["excitation"].get<bool>());
  EXPECT_NE(sp["source"], "excitation");
  const std::vector<bool> before = ValvesOf(sp);
  bool changed = false;

  // Inside it: marked, the schedule's valves, the heat pump on.
  const ExcitationSchedule day = Day(start_s);
  for (int64_t t = start_s; t < start_s + 3 * 3600; t += 900) {
    PostSamples(t, t);
    sp = Setpoints();
    ASSERT_TRUE(sp["excitation"].get<bool>()) << FormatTime(t) << ": " << sp.dump();
    EXPECT_EQ(sp["source"], "excitation");
    EXPECT_EQ(ValvesOf(sp), day.ValvesOpen(t)) << FormatTime(t);
    EXPECT_TRUE(sp["heat_pump_on"].get<bool>());
    changed = changed || ValvesOf(sp) != before;
  }
  EXPECT_TRUE(changed) << "the day's valves differ from the usual controller's";
  json got = Json(Call("GET", kH + "/model/excitation"));
  EXPECT_TRUE(got["acting"].get<bool>());
  EXPECT_EQ(got["progress"]["slots_done"], 12);
  EXPECT_EQ(got["progress"]["slots"], 96);
  ASSERT_EQ(got["opening_order"].size(), DefaultHouse().rooms.size());
  EXPECT_EQ(got["opening_order"][0], DefaultHouse().rooms[day.OpeningOrder()[0]].id);
  EXPECT_EQ(Events("excitation_started"), 1u);

  // A restart mid-day carries on with the same schedule, and the day is not "started" again.
  Open();
  const int64_t after_restart_s = start_s + 3 * 3600;
  PostSamples(after_restart_s, after_restart_s + 2 * 3600);
  sp = Setpoints();
  EXPECT_TRUE(sp["excitation"].get<bool>()) << sp.dump();
  EXPECT_EQ(ValvesOf(sp), day.ValvesOpen(after_restart_s + 2 * 3600));
  EXPECT_EQ(Json(Call("GET", kH + "/model/excitation"))["progress"]["slots_done"], 21);
  EXPECT_EQ(Events("excitation_started"), 1u);

  // DELETE ends it at once: the next step is the usual controller's.
  const api::Response cancelled = Call("DELETE", kH + "/model/excitation");
  ASSERT_EQ(cancelled.status, 200) << cancelled.body;
  EXPECT_EQ(Json(cancelled)["state"], "none");
  EXPECT_EQ(Events("excitation_ended"), 1u);
  PostSamples(after_restart_s + 2 * 3600 + 900, after_restart_s + 2 * 3600 + 900);
  sp = Setpoints();
  EXPECT_FALSE(sp["excitation"].get<bool>());
  EXPECT_NE(sp["source"], "excitation");
  EXPECT_EQ(Events("excitation_ended"), 1u);
}

TEST_F(ApiExcitation, TheDayEndsByItselfAfter24Hours) {
  PostSamples(kT0, kT0);
  ASSERT_EQ(
      Call("POST", kH + "/model/excitation", json{{"start", FormatTime(kT0 + 900)}}.dump()).status,
      200);
  PostSamples(kT0 + 900, kT0 + 900 + 86400);
  const json sp = Setpoints();
  EXPECT_FALSE(sp["excitation"].get<bool>()) << "the slot after the day";
  const json got = Json(Call("GET", kH + "/model/excitation"));
  EXPECT_EQ(got["state"], "finished");
  EXPECT_FALSE(got["acting"].get<bool>());
  EXPECT_EQ(Events("excitation_started"), 1u);
  EXPECT_EQ(Events("excitation_ended"), 1u);
}

}  // namespace
}  // namespace heatmpc::testing
