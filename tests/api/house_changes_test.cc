// A house can be changed and removed: PUT replaces its file (validated, history kept,
// estimators carried over when the rooms stay), DELETE removes it and everything stored.
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

const std::string kH = "/api/v1/houses/default";
using nlohmann::json;

using HouseChanges = ApiFixture;

TEST_F(HouseChanges, PutReplacesTheFileAndKeepsTheHistory) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  HouseConfig renamed = DefaultHouse();
  renamed.name = "Renamed house";
  renamed.rooms[0].name = "Kitchen";
  api::Response r = Call("PUT", kH, HouseToJson(renamed));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_NE(Json(r)["notes"].dump().find("the estimators carry on"), std::string::npos) << r.body;
  const json house = Json(Call("GET", kH));
  EXPECT_EQ(house["name"], "Renamed house");
  EXPECT_EQ(house["rooms"][0]["name"], "Kitchen");
  EXPECT_EQ(
      Json(Call("GET",
                kH + "/history?series=room_temperature_c.0.1"))["series"]["room_temperature_c.0.1"]
          .size(),
      1u);
  // The loop carried on: a sample in the same slot does not step again, the next one does.
  EXPECT_EQ(Json(Call("POST", kH + "/measurements", Sample(kT0 + 300, 20.0)))["control_steps_run"],
            0);
  EXPECT_EQ(Json(Call("POST", kH + "/measurements", Sample(kT0 + 900, 20.0)))["control_steps_run"],
            1);
  // Survives a restart with the new file.
  Open();
  EXPECT_EQ(Json(Call("GET", kH))["name"], "Renamed house");
}

// What GET gives can be edited and PUT back: its read-only "status" is not an unknown field.
TEST_F(HouseChanges, GetThenPutRoundTrips) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  json house = Json(Call("GET", kH));
  ASSERT_TRUE(house.contains("status"));
  house["name"] = "Edited after GET";
  api::Response r = Call("PUT", kH, house.dump());
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(Call("GET", kH))["name"], "Edited after GET");
  // A "status" that is not GET's is still an unknown field.
  house["status"] = "mine";
  r = Call("PUT", kH, house.dump());
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_EQ(Json(r)["error"]["field"], "/status");
}

TEST_F(HouseChanges, RemovingARoomRestartsTheEstimatorsAndSaysWhatToCheck) {
  ASSERT_EQ(Call("PUT", kH + "/references", R"({"rooms":{"0.1":22,"1.4":19}})").status, 200);
  HouseConfig smaller = DefaultHouse();
  smaller.rooms.pop_back();  // 1.4 goes
  smaller.inner_walls.erase(std::remove_if(smaller.inner_walls.begin(), smaller.inner_walls.end(),
                                           [](const InnerWallConfig& w) {
                                             return w.room_a == "1.4" || w.room_b == "1.4";
                                           }),
                            smaller.inner_walls.end());
  api::Response r = Call("PUT", kH, HouseToJson(smaller));
  ASSERT_EQ(r.status, 200) << r.body;
  const std::string notes = Json(r)["notes"].dump();
  EXPECT_NE(notes.find("the estimators restart"), std::string::npos) << notes;
  EXPECT_NE(notes.find("single_zone did not"), std::string::npos) << notes;
  const json refs = Json(Call("GET", kH + "/references"))["rooms"];
  EXPECT_EQ(refs.size(), 10u);
  EXPECT_EQ(refs["0.1"], 22.0) << "references of rooms that remain are kept";
  EXPECT_FALSE(refs.contains("1.4"));
  const std::string ten_rooms =
      R"({"time":"2021-01-04T00:00:00Z","room_temperatures_c":{"0.1":20}})";
  EXPECT_EQ(Json(Call("POST", kH + "/measurements", ten_rooms))["control_steps_run"], 1);
  EXPECT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 900, 20.0)).status, 422)
      << "room 1.4 is gone";
}

TEST_F(HouseChanges, RenamingARoomAfterMeasurementsKeepsTheHouseWorking) {
  // Stored samples name room 1.4; the new file calls it 1.9. Opening the replaced house
  // (and the server at its next start) reads those samples back against the new rooms.
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  HouseConfig renamed = DefaultHouse();
  for (InnerWallConfig& w : renamed.inner_walls) {
    if (w.room_a == "1.4") w.room_a = "1.9";
    if (w.room_b == "1.4") w.room_b = "1.9";
  }
  renamed.rooms.back().id = "1.9";
  api::Response r = Call("PUT", kH, HouseToJson(renamed));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Call("GET", kH + "/setpoints").status, 200);
  json sample = json::parse(Sample(kT0 + 900, 20.0));
  sample["room_temperatures_c"]["1.9"] = sample["room_temperatures_c"]["1.4"];
  sample["room_temperatures_c"].erase("1.4");
  EXPECT_EQ(Call("POST", kH + "/measurements", sample.dump()).status, 200);
  Open();
  EXPECT_EQ(Json(Call("GET", kH))["rooms"].back()["id"], "1.9");
}

TEST_F(HouseChanges, AnInvalidReplacementChangesNothing) {
  HouseConfig bad = DefaultHouse();
  bad.rooms[2].floor_capacity_j_per_k = -1.0;
  api::Response r = Call("PUT", kH, HouseToJson(bad));
  EXPECT_EQ(r.status, 422);
  EXPECT_EQ(Json(r)["error"]["field"], "/rooms/2/floor_capacity_j_per_k");
  HouseConfig other = DefaultHouse();
  other.id = "someone-else";
  r = Call("PUT", kH, HouseToJson(other));
  EXPECT_EQ(r.status, 422);
  EXPECT_EQ(Json(r)["error"]["field"], "/id");
  EXPECT_EQ(Call("PUT", "/api/v1/houses/nobody", HouseToJson(DefaultHouse())).status, 404);
  EXPECT_EQ(Call("PUT", kH, HouseToJson(DefaultHouse()), false).status, 401);
  EXPECT_EQ(Json(Call("GET", kH))["rooms"][2]["floor_capacity_j_per_k"],
            DefaultHouse().rooms[2].floor_capacity_j_per_k);
}

TEST_F(HouseChanges, DeleteRemovesTheHouseAndItsData) {
  HouseConfig extra = DefaultHouse();
  extra.id = "extra";
  ASSERT_EQ(Call("POST", "/api/v1/houses", HouseToJson(extra)).status, 201);
  ASSERT_EQ(Call("POST", "/api/v1/houses/extra/measurements", Sample(kT0, 20.0)).status, 200);
  EXPECT_EQ(Call("DELETE", "/api/v1/houses/extra", "", false).status, 401);
  EXPECT_EQ(Call("DELETE", "/api/v1/houses/extra").status, 204);
  EXPECT_EQ(Call("GET", "/api/v1/houses/extra").status, 404);
  EXPECT_EQ(Call("DELETE", "/api/v1/houses/extra").status, 404);
  EXPECT_EQ(Json(Call("GET", "/api/v1/houses")).size(), 1u);
  EXPECT_TRUE(service_->store()->samples().Series("extra", "room_temperature_c.0.1", 0, INT64_MAX)->empty());
  // The id is free again.
  EXPECT_EQ(Call("POST", "/api/v1/houses", HouseToJson(extra)).status, 201);
  EXPECT_EQ(Json(Call("GET", "/api/v1/houses/extra/setpoints"))["source"], "initial");
}

}  // namespace
}  // namespace heatmpc::testing
