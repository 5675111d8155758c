// The bill's import price and the export price from spot prices and a house's tariffs
// (core/signals/tariffs.h; docs/prices.md, "The bill's price").
#include "core/signals/tariffs.h"

#include <gtest/gtest.h>

#include "core/common/time.h"
#include "core/signals/reference_schedule.h"

namespace heatmpc {
namespace {

int64_t T(const char* iso) { return *ParseTime(iso); }

TEST(Tariffs, DanishSummerTimeStartsAndEndsOnTheLastSundaysAtOneUtc) {
  EXPECT_EQ(CopenhagenUtcOffsetS(T("2025-03-30T00:59:59Z")), 3600);
  EXPECT_EQ(CopenhagenUtcOffsetS(T("2025-03-30T01:00:00Z")), 7200);
  EXPECT_EQ(CopenhagenUtcOffsetS(T("2025-10-26T00:59:59Z")), 7200);
  EXPECT_EQ(CopenhagenUtcOffsetS(T("2025-10-26T01:00:00Z")), 3600);
  EXPECT_EQ(CopenhagenUtcOffsetS(T("2021-01-04T12:00:00Z")), 3600);
  // Local months turn at local midnight: 31 March 22:30 UTC is 1 April 00:30 CEST.
  EXPECT_EQ(DanishLocalMonth(T("2025-03-31T21:59:59Z")), 3);
  EXPECT_EQ(DanishLocalMonth(T("2025-03-31T22:00:00Z")), 4);
  EXPECT_EQ(DanishLocalMonth(T("2024-12-31T23:00:00Z")), 1);
}

TEST(Tariffs, BillPriceAddsTheLocalHoursTariffAndChargesThenVat) {
  TariffConfig t;
  t.network_tariff_dkk_per_kwh.assign(24, 0.10);
  for (int h = 17; h < 21; ++h) t.network_tariff_dkk_per_kwh[h] = 0.40;
  t.other_dkk_per_kwh = 0.80;
  t.vat_factor = 1.25;
  // 17:00 Danish summer time is 15:00 UTC: the peak tariff.
  EXPECT_NEAR(BillPriceDkkPerKwh(0.50, T("2025-10-01T15:00:00Z"), t), (0.50 + 0.40 + 0.80) * 1.25,
              1e-12);
  EXPECT_NEAR(BillPriceDkkPerKwh(0.50, T("2025-10-01T14:45:00Z"), t), (0.50 + 0.10 + 0.80) * 1.25,
              1e-12);
  EXPECT_NEAR(BillPriceDkkPerKwh(0.50, 0, TariffConfig{}), 0.50, 1e-12);  // as given
}

TEST(Tariffs, TheSummerTariffHoldsFromAprilToSeptemberAndTheWinterOneOtherwise) {
  TariffConfig t;
  t.network_tariff_dkk_per_kwh.assign(24, 0.30);         // winter
  t.network_tariff_summer_dkk_per_kwh.assign(24, 0.10);  // summer
  EXPECT_NEAR(NetworkTariffDkkPerKwh(T("2025-01-15T12:00:00Z"), t), 0.30, 1e-12);
  EXPECT_NEAR(NetworkTariffDkkPerKwh(T("2025-03-31T21:59:00Z"), t), 0.30, 1e-12);
  EXPECT_NEAR(NetworkTariffDkkPerKwh(T("2025-04-01T00:00:00Z"), t), 0.10, 1e-12);
  EXPECT_NEAR(NetworkTariffDkkPerKwh(T("2025-09-30T12:00:00Z"), t), 0.10, 1e-12);
  EXPECT_NEAR(NetworkTariffDkkPerKwh(T("2025-10-01T12:00:00Z"), t), 0.30, 1e-12);
  t.network_tariff_summer_dkk_per_kwh.clear();  // no summer tariff: the one tariff all year
  EXPECT_NEAR(NetworkTariffDkkPerKwh(T("2025-07-01T12:00:00Z"), t), 0.30, 1e-12);
}

TEST(Tariffs, TheExportPriceFollowsItsRuleFromTheSpotPriceBehindAStoredPrice) {
  TariffConfig t;
  t.network_tariff_dkk_per_kwh.assign(24, 0.20);
  t.other_dkk_per_kwh = 0.90;
  t.vat_factor = 1.25;
  const int64_t at = T("2025-01-15T12:00:00Z");
  const double bill = BillPriceDkkPerKwh(0.45, at, t);
  EXPECT_NEAR(SpotFromBillDkkPerKwh(bill, at, t), 0.45, 1e-12);
  EXPECT_EQ(ExportPriceForBillDkkPerKwh(bill, at, t), 0.0) << "rule none: surplus earns nothing";
  t.export_rule = ExportRule::kSpotMinusFee;
  t.export_fee_dkk_per_kwh = 0.05;
  EXPECT_NEAR(ExportPriceForBillDkkPerKwh(bill, at, t), 0.40, 1e-12);
  EXPECT_NEAR(ExportPriceDkkPerKwh(-0.20, t), -0.25, 1e-12) << "a negative spot price costs";
  t.export_rule = ExportRule::kFixed;
  t.export_price_dkk_per_kwh = 0.60;
  EXPECT_NEAR(ExportPriceForBillDkkPerKwh(bill, at, t), 0.60, 1e-12);
}

}  // namespace
}  // namespace heatmpc
