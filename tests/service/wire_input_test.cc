#include "service/wire_input.h"

#include <gtest/gtest.h>

#include "service/wire_output.h"
#include "tests/support/test_house.h"

namespace heatmpc::service {
namespace {

using nlohmann::json;

TEST(WireInput, SampleFieldsConvertToKelvinAndKeepAbsentFieldsEmpty) {
  const HouseConfig& house = testing::DefaultHouse();
  std::vector<Measurement> samples;
  std::vector<std::string> pointers;
  Status s = ParseMeasurements(
      json::parse(R"({"time":"2021-01-04T06:15:00Z","room_temperatures_c":{"0.2":20.0},)"
                  R"("valves_open":{"1.4":true},"outdoor_temperature_c":-3})"),
      house, {}, 10, &samples, &pointers);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(samples.size(), 1u);
  const Measurement& m = samples[0];
  EXPECT_FALSE(m.room_temperature_k[0].has_value());
  EXPECT_DOUBLE_EQ(*m.room_temperature_k[house.RoomIndex("0.2")], 293.15);
  EXPECT_TRUE(*m.valves_open[house.RoomIndex("1.4")]);
  EXPECT_DOUBLE_EQ(*m.outdoor_temperature_k, 270.15);
  EXPECT_FALSE(m.supply_temperature_k.has_value());
  // The normalised form parses back to the same sample.
  std::vector<Measurement> again;
  ASSERT_TRUE(ParseMeasurements(MeasurementToJson(m, house), house, {}, 1, &again, &pointers).ok());
  EXPECT_EQ(again[0].room_temperature_k, m.room_temperature_k);
  EXPECT_EQ(again[0].valves_open, m.valves_open);
}

TEST(WireInput, EveryProblemNamesItsField) {
  const HouseConfig& house = testing::DefaultHouse();
  struct Case {
    const char* body;
    const char* reason;
    const char* field;
  };
  const Case cases[] = {
      {R"({"room_temperatures_c":{}})", "missing", "/time"},
      {R"({"time":1})", "wrong_type", "/time"},
      {R"({"time":"2021-01-04T06:15:00Z","pv_power_w":-1})", "out_of_range", "/pv_power_w"},
      {R"({"time":"2021-01-04T06:15:00Z","valves_open":{"0.1":1}})", "wrong_type",
       "/valves_open/0.1"},
      {R"({"time":"2021-01-04T06:15:00Z","room_temperatures_c":{"a/b":1}})", "unknown_room",
       "/room_temperatures_c/a~1b"},
      {R"({"samples":[{"time":"2021-01-04T06:15:00Z"},{"time":"2021-01-04T06:15:00Z","x":1}]})",
       "unknown_field", "/samples/1/x"},
      {R"({"samples":[]})", "empty", "/samples"},
      {R"([1])", "wrong_type", ""},
  };
  for (const Case& c : cases) {
    std::vector<Measurement> samples;
    std::vector<std::string> pointers;
    const Status s = ParseMeasurements(json::parse(c.body), house, {}, 10, &samples, &pointers);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << c.body;
    EXPECT_EQ(s.reason(), c.reason) << c.body;
    EXPECT_EQ(s.field(), c.field) << c.body;
  }
}

TEST(WireInput, MalformedJsonIsMalformed) {
  StatusOr<json> out = ParseJsonBody("{\"a\": NaN}");
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kMalformed);
  EXPECT_EQ(out.status().reason(), "malformed_json");
}

TEST(WireInput, ForecastPointsMustIncreaseAndCarryTheirValue) {
  ParsedForecast f;
  EXPECT_EQ(ParseForecast(json::parse(R"({"points":[{"time":"2021-01-04T00:00:00Z"}]})"),
                          ForecastKind::kPrices, {}, 10, &f)
                .field(),
            "/points/0/price_dkk_per_kwh");
  EXPECT_EQ(
      ParseForecast(json::parse(R"({"points":[{"time":"2021-01-04T01:00:00Z","pv_power_w":1},)"
                                R"({"time":"2021-01-04T00:00:00Z","pv_power_w":1}]})"),
                    ForecastKind::kPv, {}, 10, &f)
          .field(),
      "/points/1/time");
  EXPECT_EQ(
      ParseForecast(json::parse(R"({"points":[{"time":"2021-01-04T00:00:00Z","pv_power_w":1},)"
                                R"({"time":"2021-01-04T01:00:00Z","pv_power_w":1}]})"),
                    ForecastKind::kPv, {}, 1, &f)
          .code(),
      StatusCode::kResourceExhausted);
  ASSERT_TRUE(
      ParseForecast(
          json::parse(
              R"({"issued_at":"2021-01-03T12:00:00Z","points":[{"time":"2021-01-04T00:00:00Z",)"
              R"("outdoor_temperature_c":0}]})"),
          ForecastKind::kWeather, {}, 10, &f)
          .ok());
  EXPECT_DOUBLE_EQ(f.weather[0].outdoor_temperature_k, 273.15);
  EXPECT_EQ(f.issued_at_s, 1609675200);
}

}  // namespace
}  // namespace heatmpc::service
