// Issue 16, item 11: weekly reference schedules and the away override through the API:
// validation naming the field, what the control step is given, restart.
#include <sqlite3.h>

#include "core/common/units.h"
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

const std::string kH = "/api/v1/houses/default";
using nlohmann::json;
using Schedules = ApiFixture;

// kT0 is Monday 2021-01-04 00:00 UTC, 01:00 in Copenhagen.
const char* kSetback = R"({"rooms": {"0.1": [
    {"days": ["mon", "tue", "wed", "thu", "fri"], "time": "06:00", "reference_c": 21.5},
    {"days": ["mon", "tue", "wed", "thu", "fri", "sat", "sun"], "time": "22:00", "reference_c": 18}
]}})";

double StepReferenceC(int room) {
  return CelsiusForOutput(FakeControlEngine::last_inputs.references_k.at(room));
}

TEST_F(Schedules, TheStepFollowsTheScheduleAndIsGivenItOverTheHorizon) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  EXPECT_TRUE(FakeControlEngine::last_inputs.reference_trajectory_k.empty()) << "no schedule yet";
  api::Response r = Call("PUT", kH + "/schedule", kSetback);
  ASSERT_EQ(r.status, 200) << r.body;
  const json got = Json(Call("GET", kH + "/schedule"));
  EXPECT_EQ(got, Json(r));
  EXPECT_EQ(got["time_zone"], "Europe/Copenhagen");
  EXPECT_EQ(got["rooms"]["0.1"][0]["time"], "06:00");
  EXPECT_EQ(got["rooms"]["0.1"][0]["reference_c"], 21.5);
  EXPECT_EQ(got["rooms"]["0.1"][1]["days"].size(), 7u);
  EXPECT_FALSE(got["rooms"].contains("0.2"));
  EXPECT_TRUE(got["away"].is_null());
  // 01:00 local: the night setback since Sunday 22:00; rooms without a schedule keep 21 C.
  EXPECT_EQ(Json(Call("GET", kH + "/references"))["rooms"]["0.1"], 18.0);
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 900, 20.0)).status, 200);
  EXPECT_EQ(StepReferenceC(0), 18.0);
  EXPECT_EQ(StepReferenceC(1), 21.0);
  const auto& ahead = FakeControlEngine::last_inputs.reference_trajectory_k;
  ASSERT_EQ(ahead.size(), 24u * 4u + 1u);           // the flex horizon from any slot of its hour
  EXPECT_EQ(CelsiusForOutput(ahead[18][0]), 18.0);  // 05:45 local
  EXPECT_EQ(CelsiusForOutput(ahead[19][0]), 21.5);  // 06:00 local = 05:00 UTC
  // The history series reference_c.<room> holds the reference each step used.
  const json history = Json(Call("GET", kH + "/history?series=reference_c.0.1"));
  EXPECT_EQ(history["series"]["reference_c.0.1"].back()[1], 18.0) << history.dump();
}

TEST_F(Schedules, AManualReferenceHoldsUntilTheNextSwitchPointAndAwayBeatsBoth) {
  ASSERT_EQ(Call("PUT", kH + "/schedule", kSetback).status, 200);
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  ASSERT_EQ(Call("PUT", kH + "/references", R"({"rooms": {"0.1": 23}})").status, 200);
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 900, 20.0)).status, 200);
  EXPECT_EQ(StepReferenceC(0), 23.0);
  const auto& ahead = FakeControlEngine::last_inputs.reference_trajectory_k;
  EXPECT_EQ(CelsiusForOutput(ahead[18][0]), 23.0);
  EXPECT_EQ(CelsiusForOutput(ahead[19][0]), 21.5);  // the schedule takes over at 06:00

  api::Response away = Call("PUT", kH + "/away",
                            R"({"until": "2021-01-04T03:00:00+01:00", "reference_c": 16,
                                "rooms": ["0.1", "1.4"]})");
  ASSERT_EQ(away.status, 200) << away.body;
  EXPECT_EQ(Json(away)["away"]["until"], "2021-01-04T02:00:00Z");
  EXPECT_EQ(Json(away)["away"]["rooms"], json({"0.1", "1.4"}));
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 1800, 20.0)).status, 200);
  EXPECT_EQ(StepReferenceC(0), 16.0);
  EXPECT_EQ(StepReferenceC(10), 16.0);  // 1.4
  EXPECT_EQ(StepReferenceC(1), 21.0);   // not covered
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 7200, 20.0)).status, 200);
  EXPECT_EQ(StepReferenceC(0), 23.0) << "the away override ended; the manual value holds";
  ASSERT_EQ(
      Call("PUT", kH + "/away", R"({"until": "2021-01-05T00:00:00Z", "reference_c": 17})").status,
      200);
  EXPECT_EQ(Json(Call("GET", kH + "/references"))["rooms"]["0.5"], 17.0);
  api::Response cleared = Call("DELETE", kH + "/away");
  ASSERT_EQ(cleared.status, 200) << cleared.body;
  EXPECT_TRUE(Json(cleared)["away"].is_null());
  EXPECT_EQ(Json(Call("GET", kH + "/references"))["rooms"]["0.5"], 21.0);
  EXPECT_EQ(Call("DELETE", kH + "/away", "", false).status, 401);
}

TEST_F(Schedules, BadInputIsRefusedNamingTheFieldAndStoresNothing) {
  ASSERT_EQ(Call("PUT", kH + "/schedule", kSetback).status, 200);
  const json before = Json(Call("GET", kH + "/schedule"));
  struct Case {
    std::string path, body, field, code;
    int status = 422;
  };
  const std::vector<Case> cases = {
      {"/schedule", R"({"rooms": {"9.9": []}})", "/rooms/9.9", "unknown_room"},
      {"/schedule", R"({"rooms": {"0.2": [{"days": ["mon"], "time": "7:00", "reference_c": 20}]}})",
       "/rooms/0.2/0/time", "bad_time_of_day"},
      {"/schedule",
       R"({"rooms": {"0.2": [{"days": ["mon", "dim"], "time": "07:00", "reference_c": 20}]}})",
       "/rooms/0.2/0/days/1", "bad_day"},
      {"/schedule",
       R"({"rooms": {"0.2": [{"days": ["mon"], "time": "07:00", "reference_c": 14.9}]}})",
       "/rooms/0.2/0/reference_c", "out_of_range"},
      {"/schedule", R"({"rooms": {"0.2": [{"days": ["mon"], "time": "07:00", "reference_c": 20},
                                  {"days": ["sun", "mon"], "time": "07:00", "reference_c": 19}]}})",
       "/rooms/0.2/1/time", "duplicate_switch_point"},
      {"/away", R"({"until": "2021-01-09T00:00:00Z", "reference_c": 17, "rooms": ["0.1", "7.7"]})",
       "/rooms/1", "unknown_room"},
      {"/away", R"({"until": "2021-01-09", "reference_c": 17})", "/until", "bad_time"},
      {"/away", R"({"until": "2021-01-09T00:00:00Z", "reference_c": 30})", "/reference_c",
       "out_of_range"},
  };
  for (const Case& c : cases) {
    api::Response r = Call("PUT", kH + c.path, c.body);
    EXPECT_EQ(r.status, c.status) << c.body << " -> " << r.body;
    const json e = Json(r)["error"];
    EXPECT_EQ(e["field"], c.field) << r.body;
    EXPECT_EQ(e["code"], c.code) << r.body;
  }
  // An override that has already ended at the house's clock is refused.
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 3600, 20.0)).status, 200);
  api::Response past =
      Call("PUT", kH + "/away", R"({"until": "2021-01-04T00:30:00Z", "reference_c": 17})");
  EXPECT_EQ(past.status, 422);
  EXPECT_EQ(Json(past)["error"]["field"], "/until");
  EXPECT_EQ(Json(Call("GET", kH + "/schedule")), before);
  EXPECT_EQ(Call("PUT", "/api/v1/houses/nope/schedule", kSetback).status, 404);
}

TEST_F(Schedules, ScheduleAndAwaySurviveARestartAndAreEvents) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  ASSERT_EQ(Call("PUT", kH + "/schedule", kSetback).status, 200);
  ASSERT_EQ(Call("PUT", kH + "/references", R"({"rooms": {"0.1": 23}})").status, 200);
  ASSERT_EQ(Call("PUT", kH + "/away", R"({"until": "2021-01-06T00:00:00Z", "reference_c": 17,
                                         "rooms": ["0.2"]})")
                .status,
            200);
  const json before = Json(Call("GET", kH + "/schedule"));
  const json references = Json(Call("GET", kH + "/references"));
  Open();  // a restart on the same database
  EXPECT_EQ(Json(Call("GET", kH + "/schedule")), before);
  EXPECT_EQ(Json(Call("GET", kH + "/references")), references);
  EXPECT_EQ(references["rooms"]["0.1"], 23.0);  // manual, set after Sunday 22:00
  EXPECT_EQ(references["rooms"]["0.2"], 17.0);
  sqlite3* db = nullptr;
  ASSERT_EQ(
      sqlite3_open_v2((dir_ / "db.sqlite").string().c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
      SQLITE_OK);
  std::string kinds;
  sqlite3_exec(
      db,
      "SELECT kind FROM events WHERE kind IN ('schedule_set', 'away_set', 'away_cleared') "
      "ORDER BY id",
      [](void* out, int, char** values, char**) {
        *static_cast<std::string*>(out) += std::string(values[0]) + " ";
        return 0;
      },
      &kinds, nullptr);
  sqlite3_close(db);
  EXPECT_EQ(kinds, "schedule_set away_set ");
}

}  // namespace
}  // namespace heatmpc::testing
