// Retention (docs/service.md, "Retention"): history older than the window is thinned to
// quarter-hour means that history and KPIs still read; the raw rows of those days go; what
// the house needs to resume stays. And a full database (docs/service.md, "Disk full"): a
// write answers 507 storage_full, stores nothing, reads go on, and writes work again once
// space returns.
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

const std::string kH = "/api/v1/houses/default";

class Retention : public ApiFixture {
 protected:
  void SetUp() override {
    retention_s_ = 86400;  // the smallest window, so a few days of data reach past it
    ApiFixture::SetUp();
  }
  std::string RoomSeries() const { return "room_temperature_c." + DefaultHouse().rooms[0].id; }
  nlohmann::json History(const std::string& series, int64_t from_s, int64_t to_s) {
    const api::Response r =
        Call("GET", kH + "/history?series=" + series + "&from=" + FormatTime(from_s) +
                        "&to=" + FormatTime(to_s));
    EXPECT_EQ(r.status, 200) << r.body;
    return Json(r)["series"][series];
  }
  int64_t Thin() {
    int64_t days = 0;
    Status s = service_->ThinOnce(0, &days);
    EXPECT_TRUE(s.ok()) << s.message();
    return days;
  }
};

TEST_F(Retention, OldDaysBecomeQuarterHourMeansThatHistoryAndKpisStillRead) {
  // Four days, one sample an hour; each opens a slot and steps.
  for (int k = 0; k < 96; ++k) {
    const api::Response r =
        Call("POST", kH + "/measurements", Sample(kT0 + k * 3600, 19.0 + 0.25 * (k % 8)));
    ASSERT_EQ(r.status, 200) << r.body;
  }
  const int64_t end_s = kT0 + 96 * 3600;
  const nlohmann::json before = History(RoomSeries(), kT0, end_s);
  const nlohmann::json kpis_before =
      Json(Call("GET", kH + "/kpis?from=" + FormatTime(kT0) + "&to=" + FormatTime(end_s)));
  ASSERT_EQ(before.size(), 96u);

  // Newest time kT0 + 95 h, window 1 day: days 1 and 2 end before the cutoff's day.
  EXPECT_EQ(Thin(), 2);
  EXPECT_EQ(Thin(), 0) << "nothing left to thin";

  const nlohmann::json after = History(RoomSeries(), kT0, end_s);
  ASSERT_EQ(after.size(), before.size()) << after.dump();
  for (size_t i = 0; i < before.size(); ++i) {
    EXPECT_EQ(after[i][0], before[i][0]);
    EXPECT_NEAR(after[i][1].get<double>(), before[i][1].get<double>(), 1e-4);
  }
  const nlohmann::json kpis_after =
      Json(Call("GET", kH + "/kpis?from=" + FormatTime(kT0) + "&to=" + FormatTime(end_s)));
  EXPECT_EQ(kpis_after["control_steps"], kpis_before["control_steps"]);
  EXPECT_EQ(kpis_after["fallback_steps"], kpis_before["fallback_steps"]);
  EXPECT_NEAR(kpis_after["energy_kwh"].get<double>(), kpis_before["energy_kwh"].get<double>(),
              1e-3);

  // The raw samples of the thinned days are gone; the window's are kept.
  db::Store* store = service_->store();
  EXPECT_TRUE(store->samples().Measurements("default", kT0, kT0 + 2 * 86400)->empty());
  EXPECT_EQ(store->samples().Measurements("default", kT0 + 2 * 86400, end_s)->size(), 48u);

  // A restart resumes from the kept state: the next sample steps.
  Open();
  const api::Response next = Call("POST", kH + "/measurements", Sample(end_s, 20.0));
  ASSERT_EQ(next.status, 200) << next.body;
  EXPECT_EQ(Json(next)["control_steps_run"], 1);
  EXPECT_EQ(History(RoomSeries(), kT0, end_s + 1).size(), 97u);
}

TEST_F(Retention, AQuarterHourKeepsTheMeanOfItsPointsAndALateSampleMergesIntoIt) {
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + k * 300, 19.0 + k)).status, 200);
  }
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 3 * 86400, 20.0)).status, 200);
  EXPECT_EQ(Thin(), 1);
  auto points = service_->store()->samples().Series("default", RoomSeries(), kT0, kT0 + 86400);
  ASSERT_TRUE(points.ok());
  ASSERT_EQ(points->size(), 1u);
  EXPECT_EQ((*points)[0].time_s, kT0);
  EXPECT_DOUBLE_EQ((*points)[0].value, 20.0);
  EXPECT_EQ((*points)[0].count, 3);

  // Within max_backfill_s of the last step: stored raw, then folded into the same quarter.
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 600 + 60, 24.0)).status, 200);
  EXPECT_EQ(Thin(), 1);
  points = service_->store()->samples().Series("default", RoomSeries(), kT0, kT0 + 86400);
  ASSERT_EQ(points->size(), 1u);
  EXPECT_DOUBLE_EQ((*points)[0].value, 21.0) << "(19 + 20 + 21 + 24) / 4";
  EXPECT_EQ((*points)[0].count, 4);
}

class RetentionWindow : public Retention {
 protected:
  void SetUp() override {
    retention_s_ = 4 * 86400;
    ApiFixture::SetUp();
  }
};

TEST_F(RetentionWindow, PointsFoldAfterTwoDaysSnapshotsThinToOneADayAndRewindStillResumes) {
  for (int k = 0; k < 120; ++k) {  // five days, hourly
    ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + k * 3600, 20.0)).status, 200);
  }
  // Newest kT0 + 119 h: points of days 1-2 fold (2 days kept), snapshots of days 1-3 keep
  // their first (1 day kept), nothing is older than the 4-day window.
  EXPECT_EQ(Thin(), 3);
  EXPECT_EQ(service_->store()->samples().Measurements("default", kT0, kT0 + 86400)->size(), 24u)
      << "raw samples stay for the window";
  EXPECT_EQ(History(RoomSeries(), kT0, kT0 + 120 * 3600).size(), 120u);
  // A rewind into day 2 resumes from that day's first snapshot.
  ASSERT_EQ(
      Call("POST", kH + "/clock/rewind", R"({"to":")" + FormatTime(kT0 + 30 * 3600) + "\"}").status,
      200);
  EXPECT_EQ(Json(Call("GET", kH))["status"]["last_step"], FormatTime(kT0 + 24 * 3600));
}

class DiskFull : public ApiFixture {};

TEST_F(DiskFull, WritesAnswer507StoreNothingReadsGoOnAndSpaceReturning) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  const nlohmann::json setpoints = Json(Call("GET", kH + "/setpoints"));
  // No more pages than the file has now: the next write that needs a page fails.
  ASSERT_TRUE(service_->store()->SetMaxPageCount(1).ok());
  const std::string room = "room_temperature_c." + DefaultHouse().rooms[0].id;
  const std::string history = kH + "/history?series=" + room + ",heat_pump_electric_power_w," +
                              "setpoint_supply_temperature_c&from=" + FormatTime(kT0);
  api::Response full;
  std::string stored_before;
  int64_t t = kT0;
  for (int k = 1; k < 2000; ++k) {
    stored_before = Call("GET", history).body;
    t = kT0 + k * 300;  // every third sample opens a slot
    full = Call("POST", kH + "/measurements", Sample(t, 20.0 + 0.01 * k));
    if (full.status != 200) break;
  }
  ASSERT_EQ(full.status, 507) << full.body;
  EXPECT_EQ(Json(full)["error"]["code"], "storage_full");
  EXPECT_NE(Json(full)["error"]["message"].get<std::string>().find("full"), std::string::npos);
  EXPECT_EQ(Call("GET", history).body, stored_before) << "nothing of the refused post stored";
  const api::Response read = Call("GET", kH + "/setpoints");
  EXPECT_EQ(read.status, 200);
  const nlohmann::json house = Json(Call("GET", kH));
  EXPECT_NE(house["status"]["storage_error"].get<std::string>().find("full"), std::string::npos)
      << house.dump();
  (void)setpoints;

  // Space returns (the limit is lifted): the same post succeeds without a restart.
  ASSERT_TRUE(service_->store()->SetMaxPageCount(0).ok());
  const api::Response again = Call("POST", kH + "/measurements", Sample(t, 20.5));
  EXPECT_EQ(again.status, 200) << again.body;
  EXPECT_TRUE(Json(Call("GET", kH))["status"]["storage_error"].is_null());
}

}  // namespace
}  // namespace heatmpc::testing
