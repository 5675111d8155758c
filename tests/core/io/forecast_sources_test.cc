// The house file's optional "forecast_sources" section: defaults off, every field checked
// with its JSON pointer, and the section alone as PUT .../forecast-sources takes it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/io/house_file.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using nlohmann::json;

FieldProblems WithSection(const json& section) {
  json house = json::parse(HouseToJson(testing::DefaultHouse()));
  house["forecast_sources"] = section;
  return ParseHouseJson(house.dump()).problems;
}

TEST(ForecastSources, OffByDefaultAndRoundTrips) {
  const HouseConfig& house = testing::DefaultHouse();
  EXPECT_FALSE(house.forecast_sources.prices.enabled);
  EXPECT_FALSE(house.forecast_sources.weather.enabled);
  json section = {{"prices", {{"enabled", true}, {"area", "DK2"}}},
                  {"weather", {{"enabled", true}, {"latitude_deg", 56.1}}},
                  {"tariffs",
                   {{"network_tariff_dkk_per_kwh", std::vector<double>(24, 0.2)},
                    {"other_dkk_per_kwh", 0.9},
                    {"vat_factor", 1.25}}}};
  json file = json::parse(HouseToJson(house));
  file["forecast_sources"] = section;
  HouseFileResult parsed = ParseHouseJson(file.dump());
  ASSERT_TRUE(parsed.ok()) << parsed.problems.front().path << ": "
                           << parsed.problems.front().message;
  const ForecastSourcesConfig& f = parsed.house.forecast_sources;
  EXPECT_TRUE(f.prices.enabled);
  EXPECT_EQ(f.prices.area, "DK2");
  EXPECT_EQ(f.weather.latitude_deg, 56.1);
  EXPECT_EQ(f.tariffs.network_tariff_dkk_per_kwh.size(), 24u);
  HouseFileResult again = ParseHouseJson(HouseToJson(parsed.house));
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.house.forecast_sources.tariffs.vat_factor, 1.25);
}

TEST(ForecastSources, EveryProblemNamesItsField) {
  auto first = [](const FieldProblems& p) { return p.empty() ? "" : p.front().path; };
  EXPECT_EQ(first(WithSection({{"prices", {{"area", "SE3"}}}})), "/forecast_sources/prices/area");
  EXPECT_EQ(first(WithSection({{"prices", {{"enabled", "yes"}}}})),
            "/forecast_sources/prices/enabled");
  EXPECT_EQ(first(WithSection({{"prices", {{"refresh_interval_s", 10}}}})),
            "/forecast_sources/prices/refresh_interval_s");
  EXPECT_EQ(first(WithSection({{"weather", {{"latitude_deg", 91}}}})),
            "/forecast_sources/weather/latitude_deg");
  EXPECT_EQ(first(WithSection({{"weather", {{"provider", "yr"}}}})),
            "/forecast_sources/weather/provider");
  EXPECT_EQ(first(WithSection({{"tariffs", {{"network_tariff_dkk_per_kwh", {0.1, 0.2}}}}})),
            "/forecast_sources/tariffs/network_tariff_dkk_per_kwh");
  std::vector<double> hours(24, 0.1);
  hours[17] = 99;
  EXPECT_EQ(first(WithSection({{"tariffs", {{"network_tariff_dkk_per_kwh", hours}}}})),
            "/forecast_sources/tariffs/network_tariff_dkk_per_kwh/17");
  EXPECT_EQ(first(WithSection({{"tariffs", {{"vat_factor", 0.5}}}})),
            "/forecast_sources/tariffs/vat_factor");
  EXPECT_EQ(first(WithSection({{"tarifs", json::object()}})), "/forecast_sources/tarifs");
  EXPECT_EQ(first(WithSection({{"tariffs", {{"export_rule", "sell"}}}})),
            "/forecast_sources/tariffs/export_rule");
  EXPECT_EQ(first(WithSection({{"tariffs", {{"export_fee_dkk_per_kwh", 50}}}})),
            "/forecast_sources/tariffs/export_fee_dkk_per_kwh");
  EXPECT_EQ(
      first(WithSection(
          {{"tariffs", {{"network_tariff_summer_dkk_per_kwh", std::vector<double>(24, 0.1)}}}})),
      "/forecast_sources/tariffs/network_tariff_dkk_per_kwh")
      << "a summer tariff needs the winter one";
  EXPECT_EQ(first(WithSection({{"tariffs", {{"uploaded_prices_are_spot", 1}}}})),
            "/forecast_sources/tariffs/uploaded_prices_are_spot");
}

TEST(ForecastSources, TheSeasonalTariffAndTheExportRuleRoundTrip) {
  json file = json::parse(HouseToJson(testing::DefaultHouse()));
  file["forecast_sources"] = {{"tariffs",
                               {{"network_tariff_dkk_per_kwh", std::vector<double>(24, 0.3)},
                                {"network_tariff_summer_dkk_per_kwh", std::vector<double>(24, 0.1)},
                                {"uploaded_prices_are_spot", true},
                                {"export_rule", "spot_minus_fee"},
                                {"export_fee_dkk_per_kwh", 0.05}}}};
  HouseFileResult parsed = ParseHouseJson(file.dump());
  ASSERT_TRUE(parsed.ok()) << parsed.problems.front().path;
  const TariffConfig& t = parsed.house.forecast_sources.tariffs;
  EXPECT_EQ(t.export_rule, ExportRule::kSpotMinusFee);
  EXPECT_TRUE(t.uploaded_prices_are_spot);
  EXPECT_TRUE(t.Any());
  HouseFileResult again = ParseHouseJson(HouseToJson(parsed.house));
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.house.forecast_sources.tariffs.network_tariff_summer_dkk_per_kwh,
            std::vector<double>(24, 0.1));
  EXPECT_EQ(again.house.forecast_sources.tariffs.export_fee_dkk_per_kwh, 0.05);
  EXPECT_EQ(json::parse(HouseToJson(again.house))["forecast_sources"]["tariffs"]["export_rule"],
            "spot_minus_fee");
  EXPECT_FALSE(testing::DefaultHouse().forecast_sources.tariffs.Any()) << "no tariffs by default";
}

TEST(ForecastSources, TheSectionAloneParsesWithPointersIntoIt) {
  ForecastSourcesConfig config;
  EXPECT_TRUE(ParseForecastSourcesJson(R"({"prices":{"enabled":true}})", &config).empty());
  EXPECT_TRUE(config.prices.enabled);
  auto problems = ParseForecastSourcesJson(R"({"prices":{"area":"DK3"}})", &config);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].path, "/prices/area");
  EXPECT_EQ(config.prices.area, "DK1");  // unchanged on a problem
  EXPECT_FALSE(ParseForecastSourcesJson("[1]", &config).empty());
}

}  // namespace
}  // namespace heatmpc
