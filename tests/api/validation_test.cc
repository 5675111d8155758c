#include "api/validation.h"

#include <gtest/gtest.h>

#include "api/router.h"
#include "core/common/time.h"
#include "tests/support/test_house.h"

namespace heatmpc::api {
namespace {

using nlohmann::json;

TEST(ApiTime, ParsesZAndOffsetsAndFormatsUtc) {
  EXPECT_EQ(ParseTime("2021-01-04T06:15:00Z"), 1609740900);
  EXPECT_EQ(ParseTime("2021-01-04T07:15:00+01:00"), 1609740900);
  EXPECT_EQ(ParseTime("2021-01-04T05:45:00.999-0030"), 1609740900);
  EXPECT_EQ(FormatTime(1609740900), "2021-01-04T06:15:00Z");
  EXPECT_EQ(FormatTime(951782400), "2000-02-29T00:00:00Z");
  for (const char* bad :
       {"2021-01-04T06:15:00", "2021-02-30T00:00:00Z", "2021-01-04 06:15:00Z",
        "2021-13-01T00:00:00Z", "2021-01-04T24:00:00Z", "x", "", "2021-01-04T06:15:00Zjunk"}) {
    EXPECT_FALSE(ParseTime(bad).has_value()) << bad;
  }
}

TEST(ApiValidation, SampleFieldsConvertToKelvinAndKeepAbsentFieldsEmpty) {
  const HouseConfig& house = testing::DefaultHouse();
  std::vector<Measurement> samples;
  std::vector<std::string> pointers;
  ApiError error;
  ASSERT_TRUE(ParseMeasurements(
      json::parse(R"({"time":"2021-01-04T06:15:00Z","room_temperatures_c":{"0.2":20.0},)"
                  R"("valves_open":{"1.4":true},"outdoor_temperature_c":-3})"),
      house, {}, 10, &samples, &pointers, &error))
      << error.message;
  ASSERT_EQ(samples.size(), 1u);
  const Measurement& m = samples[0];
  EXPECT_FALSE(m.room_temperature_k[0].has_value());
  EXPECT_DOUBLE_EQ(*m.room_temperature_k[house.RoomIndex("0.2")], 293.15);
  EXPECT_TRUE(*m.valves_open[house.RoomIndex("1.4")]);
  EXPECT_DOUBLE_EQ(*m.outdoor_temperature_k, 270.15);
  EXPECT_FALSE(m.supply_temperature_k.has_value());
  // The normalised form parses back to the same sample.
  std::vector<Measurement> again;
  ASSERT_TRUE(
      ParseMeasurements(MeasurementToJson(m, house), house, {}, 1, &again, &pointers, &error));
  EXPECT_EQ(again[0].room_temperature_k, m.room_temperature_k);
  EXPECT_EQ(again[0].valves_open, m.valves_open);
}

TEST(ApiValidation, EveryProblemNamesItsField) {
  const HouseConfig& house = testing::DefaultHouse();
  struct Case {
    const char* body;
    int status;
    const char* field;
  };
  const Case cases[] = {
      {R"({"room_temperatures_c":{}})", 422, "/time"},
      {R"({"time":1})", 422, "/time"},
      {R"({"time":"2021-01-04T06:15:00Z","pv_power_w":-1})", 422, "/pv_power_w"},
      {R"({"time":"2021-01-04T06:15:00Z","valves_open":{"0.1":1}})", 422, "/valves_open/0.1"},
      {R"({"time":"2021-01-04T06:15:00Z","room_temperatures_c":{"a/b":1}})", 422,
       "/room_temperatures_c/a~1b"},
      {R"({"samples":[{"time":"2021-01-04T06:15:00Z"},{"time":"2021-01-04T06:15:00Z","x":1}]})",
       422, "/samples/1/x"},
      {R"({"samples":[]})", 422, "/samples"},
      {R"([1])", 422, ""},
  };
  for (const Case& c : cases) {
    std::vector<Measurement> samples;
    std::vector<std::string> pointers;
    ApiError error;
    EXPECT_FALSE(ParseMeasurements(json::parse(c.body), house, {}, 10, &samples, &pointers, &error))
        << c.body;
    EXPECT_EQ(error.status, c.status) << c.body;
    EXPECT_EQ(error.field, c.field) << c.body;
  }
}

TEST(ApiValidation, MalformedJsonAndContentType) {
  json out;
  ApiError error;
  EXPECT_FALSE(ParseJsonBody("{\"a\": NaN}", &out, &error));
  EXPECT_EQ(error.status, 400);
  EXPECT_TRUE(CheckJsonContentType("application/json; charset=utf-8", &error));
  EXPECT_FALSE(CheckJsonContentType("text/json", &error));
  EXPECT_EQ(error.status, 415);
}

TEST(ApiValidation, ForecastPointsMustIncreaseAndCarryTheirValue) {
  ParsedForecast f;
  ApiError error;
  EXPECT_FALSE(ParseForecast(json::parse(R"({"points":[{"time":"2021-01-04T00:00:00Z"}]})"),
                             ForecastKind::kPrices, {}, 10, &f, &error));
  EXPECT_EQ(error.field, "/points/0/price_dkk_per_kwh");
  EXPECT_FALSE(
      ParseForecast(json::parse(R"({"points":[{"time":"2021-01-04T01:00:00Z","pv_power_w":1},)"
                                R"({"time":"2021-01-04T00:00:00Z","pv_power_w":1}]})"),
                    ForecastKind::kPv, {}, 10, &f, &error));
  EXPECT_EQ(error.field, "/points/1/time");
  ASSERT_TRUE(ParseForecast(
      json::parse(R"({"issued_at":"2021-01-03T12:00:00Z","points":[{"time":"2021-01-04T00:00:00Z",)"
                  R"("outdoor_temperature_c":0}]})"),
      ForecastKind::kWeather, {}, 10, &f, &error));
  EXPECT_DOUBLE_EQ(f.weather[0].outdoor_temperature_k, 273.15);
  EXPECT_EQ(f.issued_at_s, 1609675200);
}

TEST(ApiRouter, PatternsMatchSegmentsAndTheRest) {
  PathParams p;
  EXPECT_TRUE(MatchPattern("/api/v1/houses/{house}/setpoints", "/api/v1/houses/h1/setpoints", &p));
  EXPECT_EQ(p["house"], "h1");
  EXPECT_FALSE(MatchPattern("/api/v1/houses/{house}", "/api/v1/houses/h1/setpoints", &p));
  EXPECT_FALSE(MatchPattern("/api/v1/houses/{house}", "/api/v1/houses/", &p));
  EXPECT_TRUE(MatchPattern("/static/{path+}", "/static/a/b.js", &p));
  EXPECT_EQ(p["path"], "a/b.js");
  EXPECT_FALSE(MatchPattern("/static/{path+}", "/static/", &p));
}

TEST(ApiRouter, TokensCompareExactly) {
  EXPECT_TRUE(TokensEqual("abc", "abc"));
  EXPECT_FALSE(TokensEqual("abd", "abc"));
  EXPECT_FALSE(TokensEqual("abcd", "abc"));
  EXPECT_FALSE(TokensEqual("ab", "abc"));
  EXPECT_FALSE(TokensEqual("", ""));  // an empty expected token refuses everything
}

}  // namespace
}  // namespace heatmpc::api
