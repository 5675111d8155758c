// How samples are kept in the store (service/stored_sample.h): exactly what the core held,
// independent of the REST format, and samples stored in the REST format before still read.
#include "service/stored_sample.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/common/units.h"
#include "service/wire_output.h"
#include "tests/support/test_house.h"

namespace heatmpc::service {
namespace {

using testing::DefaultHouse;

Measurement ASample(const HouseConfig& house) {
  Measurement m;
  m.time_s = 1610000000;
  m.room_temperature_k.assign(house.rooms.size(), std::nullopt);
  m.valves_open.assign(house.rooms.size(), std::nullopt);
  // A posted 20.4 C is 293.54999999999995 K: REST's Celsius rounds it for people.
  m.room_temperature_k[0] = KelvinFromCelsius(20.4);
  m.room_temperature_k[3] = 294.123456789012345;
  m.valves_open[0] = true;
  m.valves_open[5] = false;
  m.outdoor_temperature_k = 271.15 + 1e-9;
  m.heat_pump_electric_power_w = 1234.5678901234;
  m.pv_power_w = 0.0;
  return m;
}

void ExpectSame(const Measurement& a, const Measurement& b) {
  EXPECT_EQ(a.time_s, b.time_s);
  EXPECT_EQ(a.room_temperature_k, b.room_temperature_k);
  EXPECT_EQ(a.valves_open, b.valves_open);
  EXPECT_EQ(a.outdoor_temperature_k, b.outdoor_temperature_k);
  EXPECT_EQ(a.solar_irradiance_w_m2, b.solar_irradiance_w_m2);
  EXPECT_EQ(a.supply_temperature_k, b.supply_temperature_k);
  EXPECT_EQ(a.return_temperature_k, b.return_temperature_k);
  EXPECT_EQ(a.heat_pump_electric_power_w, b.heat_pump_electric_power_w);
  EXPECT_EQ(a.pv_power_w, b.pv_power_w);
}

TEST(StoredSample, RoundTripsBitForBitAndLeavesAbsentValuesAbsent) {
  const HouseConfig house = DefaultHouse();
  const Measurement m = ASample(house);
  const std::string body = EncodeStoredSample(m, house);
  // Not the REST body: its own version and kelvin.
  const nlohmann::json j = nlohmann::json::parse(body);
  EXPECT_EQ(j.at("stored_sample"), 1);
  EXPECT_FALSE(j.contains("room_temperatures_c"));
  EXPECT_FALSE(j.contains("supply_temperature_k"));
  StatusOr<Measurement> back = DecodeStoredSample(body, house, InputRanges{});
  ASSERT_TRUE(back.ok()) << back.status().message();
  ExpectSame(*back, m);
}

TEST(StoredSample, ReadsTheRestBodiesStoredBefore) {
  const HouseConfig house = DefaultHouse();
  const Measurement m = ASample(house);
  // What 0.1-0.2 stored: the REST body, Celsius rounded to a micro-kelvin.
  const std::string legacy = MeasurementToJson(m, house).dump();
  StatusOr<Measurement> back = DecodeStoredSample(legacy, house, InputRanges{});
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->time_s, m.time_s);
  EXPECT_NEAR(*back->room_temperature_k[3], *m.room_temperature_k[3], 1e-6);
  EXPECT_EQ(back->valves_open, m.valves_open);
  EXPECT_NEAR(*back->heat_pump_electric_power_w, *m.heat_pump_electric_power_w, 1e-9);
  EXPECT_FALSE(back->supply_temperature_k.has_value());
}

TEST(StoredSample, LeavesOutRoomsTheHouseNoLongerHasInBothFormats) {
  const HouseConfig before = DefaultHouse();
  const Measurement m = ASample(before);
  HouseConfig after = before;
  after.rooms[0].id = "renamed";  // room 0's entries name no room of this house now
  for (const std::string& body :
       {EncodeStoredSample(m, before), MeasurementToJson(m, before).dump()}) {
    StatusOr<Measurement> back = DecodeStoredSample(body, after, InputRanges{});
    ASSERT_TRUE(back.ok()) << back.status().message() << " " << body;
    EXPECT_FALSE(back->room_temperature_k[0].has_value());
    EXPECT_FALSE(back->valves_open[0].has_value());
    EXPECT_NEAR(*back->room_temperature_k[3], *m.room_temperature_k[3], 1e-6);
    EXPECT_TRUE(back->outdoor_temperature_k.has_value());
  }
}

TEST(StoredSample, NamesWhatDoesNotParse) {
  const HouseConfig house = DefaultHouse();
  const std::string room = house.rooms[1].id;
  struct Case {
    std::string body, names;
  };
  const Case cases[] = {
      {"not json", "not JSON"},
      {R"({"stored_sample": 2, "time_s": 0})", "version 2"},
      {R"({"stored_sample": 1})", "time_s"},
      {R"({"stored_sample": 1, "time_s": 0, "rooms": {")" + room +
           R"(": {"temperature_k": "294"}}})",
       "rooms." + room + ".temperature_k"},
      {R"({"stored_sample": 1, "time_s": 0, "rooms": {")" + room + R"(": {"valve_open": 1}}})",
       "rooms." + room + ".valve_open"},
      {R"({"stored_sample": 1, "time_s": 0, "pv_power_w": null})", "pv_power_w"},
  };
  for (const Case& c : cases) {
    StatusOr<Measurement> m = DecodeStoredSample(c.body, house, InputRanges{});
    ASSERT_FALSE(m.ok()) << c.body;
    EXPECT_NE(m.status().message().find(c.names), std::string::npos)
        << c.body << ": " << m.status().message();
  }
}

}  // namespace
}  // namespace heatmpc::service
