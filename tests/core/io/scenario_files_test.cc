// Scenarios for `heatmpc simulate` (core/io/scenario_files.h): a house file's tariffs turn
// the data's spot prices into the bill's (docs/prices.md, "The bill's price").
#include "core/io/scenario_files.h"

#include <gtest/gtest.h>

#include "core/signals/tariffs.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

TEST(ScenarioFiles, AHouseWithTariffsPaysTheBillsPriceOfTheSpotPrices) {
  ScenarioRequest request;
  request.name = "synthetic";
  request.days = 2;
  HouseConfig house = testing::DefaultHouse();
  StatusOr<Scenario> spot = BuildScenario(request, house);
  ASSERT_TRUE(spot.ok());
  TariffConfig& t = house.forecast_sources.tariffs;
  t.network_tariff_dkk_per_kwh.assign(24, 0.15);
  for (int h = 17; h < 21; ++h) t.network_tariff_dkk_per_kwh[static_cast<size_t>(h)] = 0.60;
  t.other_dkk_per_kwh = 0.9;
  t.vat_factor = 1.25;
  StatusOr<Scenario> bill = BuildScenario(request, house);
  ASSERT_TRUE(bill.ok());
  ASSERT_EQ(bill->prices.size(), spot->prices.size());
  ASSERT_FALSE(spot->prices.empty());
  for (size_t i = 0; i < spot->prices.size(); ++i) {
    EXPECT_NEAR(bill->prices[i].price_dkk_per_kwh,
                BillPriceDkkPerKwh(spot->prices[i].price_dkk_per_kwh, spot->prices[i].time_s, t),
                1e-12);
  }
  EXPECT_NE(bill->description.find("tariffs"), std::string::npos);
}

}  // namespace
}  // namespace heatmpc
