#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/common/time.h"
#include "server/automation/fetchers/energi_data_service.h"
#include "server/automation/fetchers/open_meteo.h"
#include "tests/support/test_house.h"

namespace heatmpc::cli {
namespace {

std::string Fixture(const std::string& name) {
  std::ifstream in(testing::SourcePath("tests/fixtures/forecasts/" + name));
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_FALSE(text.str().empty()) << name;
  return text.str();
}

int64_t T(const char* iso) { return *ParseTime(iso); }

TEST(EnergiDataService, QuarterHourPricesKeepTheirResolution) {
  auto prices = ParseDayAheadPrices(Fixture("eds_dayaheadprices_dk1_2025-10-01.json"), "DK1");
  ASSERT_TRUE(prices.ok()) << prices.status().message();
  ASSERT_EQ(prices->size(), 192u);
  EXPECT_EQ((*prices)[0].time_s, T("2025-10-01T00:00:00Z"));
  EXPECT_EQ((*prices)[1].time_s - (*prices)[0].time_s, 900);
  EXPECT_NEAR((*prices)[0].spot_dkk_per_kwh, 0.45004, 1e-9);  // 450.04 DKK/MWh
  EXPECT_NEAR((*prices)[1].spot_dkk_per_kwh, 0.46134, 1e-9);  // a different quarter
  // The last period has no DKK price: its EUR price at the central rate.
  EXPECT_NEAR(prices->back().spot_dkk_per_kwh, 7.46038 * 64.82 / 1000.0, 1e-9);
}

TEST(EnergiDataService, HourlyElspotpricesParseToo) {
  auto prices = ParseDayAheadPrices(Fixture("eds_elspotprices_dk2_2021-01-04.json"), "DK2");
  ASSERT_TRUE(prices.ok()) << prices.status().message();
  ASSERT_EQ(prices->size(), 24u);
  EXPECT_EQ((*prices)[1].time_s - (*prices)[0].time_s, 3600);
}

TEST(EnergiDataService, AnotherAreaOrAnErrorBodyIsAFailure) {
  auto dk2 = ParseDayAheadPrices(Fixture("eds_dayaheadprices_dk1_2025-10-01.json"), "DK2");
  EXPECT_EQ(dk2.status().code(), StatusCode::kNotFound);
  auto error = ParseDayAheadPrices(Fixture("eds_error_400.json"), "DK1");
  EXPECT_EQ(error.status().code(), StatusCode::kMalformed);
  EXPECT_EQ(ParseDayAheadPrices("<html>", "DK1").status().code(), StatusCode::kMalformed);
}

TEST(EnergiDataService, ANumberBeyondDoubleIsMalformedNotACrash) {
  auto prices =
      ParseDayAheadPrices(R"({"records":[{"PriceArea":"DK1","DayAheadPriceDKK":1e400}]})", "DK1");
  EXPECT_EQ(prices.status().code(), StatusCode::kMalformed);
}

TEST(EnergiDataService, PathAsksForTheAreaInUtcSorted) {
  const std::string path =
      DayAheadPricesPath("DK2", T("2025-10-01T00:00:00Z"), T("2025-10-04T00:00:00Z"));
  EXPECT_NE(path.find("/dataset/DayAheadPrices?start=2025-10-01T00:00&end=2025-10-04T00:00"),
            std::string::npos)
      << path;
  EXPECT_NE(path.find("timezone=UTC"), std::string::npos);
  EXPECT_NE(path.find("%22DK2%22"), std::string::npos) << path;
}

TEST(OpenMeteo, RadiationOfTheHourEndingAtTIsStoredAtTheHourStart) {
  auto weather = ParseOpenMeteo(Fixture("open_meteo_forecast_lyngby_2025-09-30.json"));
  ASSERT_TRUE(weather.ok()) << weather.status().message();
  // 96 hours, the last one null, and the hour before it loses its radiation: 94 complete.
  ASSERT_EQ(weather->size(), 94u);
  EXPECT_EQ((*weather)[0].time_s, T("2025-09-30T00:00:00Z"));
  // The fixture's radiation at 12:00 UTC (the mean of 11-12) belongs to 11:00.
  const WeatherSample& eleven = (*weather)[11];
  EXPECT_EQ(eleven.time_s, T("2025-09-30T11:00:00Z"));
  EXPECT_NEAR(eleven.solar_irradiance_w_m2, 416.4, 0.05);
  EXPECT_EQ((*weather)[3].solar_irradiance_w_m2, 0.0);  // night
}

TEST(OpenMeteo, ErrorBodyAndWrongUnitsAreFailures) {
  auto error = ParseOpenMeteo(Fixture("open_meteo_error_400.json"));
  EXPECT_EQ(error.status().code(), StatusCode::kMalformed);
  EXPECT_NE(error.status().message().find("Latitude"), std::string::npos);
  std::string fahrenheit = Fixture("open_meteo_forecast_lyngby_2025-09-30.json");
  fahrenheit.replace(fahrenheit.find("°C"), std::string("°C").size(), "°F");
  EXPECT_EQ(ParseOpenMeteo(fahrenheit).status().code(), StatusCode::kMalformed);
}

TEST(OpenMeteo, HostileBodiesAreMalformedNotACrash) {
  const std::string hourly =
      R"("hourly":{"time":[1759190400,1759194000],"temperature_2m":[10.0,11.0],)"
      R"("shortwave_radiation":[0,5]})";
  for (const std::string& body :
       {std::string(R"({"latitude":1e400,)") + hourly + "}",
        "{" + hourly + R"(,"hourly_units":[]})",
        "{" + hourly + R"(,"hourly_units":{"temperature_2m":5}})",
        "{" + hourly + R"(,"utc_offset_seconds":1e300})",
        "{" + hourly + R"(,"utc_offset_seconds":"+01:00"})",
        std::string(R"({"error":true,"reason":42})"),
        std::string(R"({"hourly":{"time":[-9223372036854775808],"temperature_2m":[1],)"
                    R"("shortwave_radiation":[1]}})"),
        std::string(R"({"hourly":{"time":[18446744073709551615],"temperature_2m":[1],)"
                    R"("shortwave_radiation":[1]}})")}) {
    auto weather = ParseOpenMeteo(body);
    EXPECT_EQ(weather.status().code(), StatusCode::kMalformed) << body;
  }
  EXPECT_TRUE(ParseOpenMeteo("{" + hourly + R"(,"utc_offset_seconds":3600})").ok());
}

TEST(OpenMeteo, PathAsksForUnixTimesInGmt) {
  const std::string path = OpenMeteoPath(55.78, 12.52);
  EXPECT_NE(path.find("latitude=55.7800&longitude=12.5200"), std::string::npos) << path;
  EXPECT_NE(path.find("hourly=temperature_2m,shortwave_radiation"), std::string::npos);
  EXPECT_NE(path.find("timeformat=unixtime"), std::string::npos);
}

}  // namespace
}  // namespace heatmpc::cli
