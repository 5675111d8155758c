#include "core/signals/tariffs.h"

#include "core/signals/reference_schedule.h"

namespace heatmpc {
namespace {

// Days since 1970-01-01 to the civil month (Howard Hinnant's civil_from_days).
int CivilMonth(int64_t days) {
  days += 719468;
  const int64_t era = (days >= 0 ? days : days - 146096) / 146097;
  const int64_t doe = days - era * 146097;
  const int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const int64_t mp = (5 * doy + 2) / 153;
  return static_cast<int>(mp + (mp < 10 ? 3 : -9));
}

int DanishLocalHour(int64_t utc_s) {
  const int64_t local = utc_s + CopenhagenUtcOffsetS(utc_s);
  return static_cast<int>(((local % 86400) + 86400) % 86400 / 3600);
}

}  // namespace

int DanishLocalMonth(int64_t utc_s) {
  const int64_t local = utc_s + CopenhagenUtcOffsetS(utc_s);
  const int64_t days = local >= 0 ? local / 86400 : (local - 86399) / 86400;
  return CivilMonth(days);
}

double NetworkTariffDkkPerKwh(int64_t time_s, const TariffConfig& t) {
  const int month = DanishLocalMonth(time_s);
  const bool summer = month >= 4 && month <= 9;
  const std::vector<double>& tariff = summer && t.network_tariff_summer_dkk_per_kwh.size() == 24
                                          ? t.network_tariff_summer_dkk_per_kwh
                                          : t.network_tariff_dkk_per_kwh;
  return tariff.size() == 24 ? tariff[static_cast<size_t>(DanishLocalHour(time_s))] : 0.0;
}

double BillPriceDkkPerKwh(double spot_dkk_per_kwh, int64_t time_s, const TariffConfig& t) {
  return (spot_dkk_per_kwh + NetworkTariffDkkPerKwh(time_s, t) + t.other_dkk_per_kwh) *
         t.vat_factor;
}

double SpotFromBillDkkPerKwh(double bill_dkk_per_kwh, int64_t time_s, const TariffConfig& t) {
  // vat_factor is validated into [1, 2].
  return bill_dkk_per_kwh / t.vat_factor - NetworkTariffDkkPerKwh(time_s, t) - t.other_dkk_per_kwh;
}

double ExportPriceDkkPerKwh(double spot_dkk_per_kwh, const TariffConfig& t) {
  switch (t.export_rule) {
    case ExportRule::kNone:
      return 0.0;
    case ExportRule::kSpotMinusFee:
      return spot_dkk_per_kwh - t.export_fee_dkk_per_kwh;
    case ExportRule::kFixed:
      return t.export_price_dkk_per_kwh;
  }
  return 0.0;
}

double ExportPriceForBillDkkPerKwh(double bill_dkk_per_kwh, int64_t time_s, const TariffConfig& t) {
  return ExportPriceDkkPerKwh(SpotFromBillDkkPerKwh(bill_dkk_per_kwh, time_s, t), t);
}

}  // namespace heatmpc
